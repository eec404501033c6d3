# bench_pipeline: the live frame path (issue 19) on a recording's frames, stage by stage.
if(TARGET tofnav_sim)
  tofnav_add_bench(bench_pipeline SOURCES pipeline_bench.cpp
                   DEPS tofnav::pipeline tofnav::drf tofnav::sim tofnav::io)
  target_compile_definitions(bench_pipeline PRIVATE TOFNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
