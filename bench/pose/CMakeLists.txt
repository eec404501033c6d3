if(TARGET tofnav_sim)
  tofnav_add_bench(bench_pose SOURCES pose_bench.cpp DEPS tofnav::pose tofnav::sim)
endif()
