# bench_pipeline: the live frame path (issue 19) on a recording's frames, stage by stage.
if(TARGET tofnav_sim)
  tofnav_add_bench(bench_pipeline SOURCES pipeline_bench.cpp
                   DEPS tofnav::pipeline tofnav::drf tofnav::sim tofnav::io)
  target_compile_definitions(bench_pipeline PRIVATE TOFNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# bench_soak: 10^5 frames of a looped recording through Pipeline::process, resident memory and
# per-frame time per block, each frame scored as `tofnav track --report` does (issue 21).
if(TARGET tofnav_sim)
  tofnav_add_bench(bench_soak SOURCES soak_pipeline.cpp
                   DEPS tofnav::pipeline tofnav::drf tofnav::sim tofnav::io tofnav::eval)
endif()
