# pipeline: the frame loop (acquisition and processing threads), one frame through the whole
# tracking chain (Pipeline), and the navigation workflow driven by its results.
tofnav_add_module(pipeline
  SOURCES acquisition_gate.cpp frame_loop.cpp frame_times.cpp pipeline.cpp detection_worker.cpp instrument_checks.cpp navigation_run.cpp
          live_source.cpp watchdog.cpp params_json.cpp model_cache.cpp
  DEPS tofnav::sensor tofnav::core tofnav::camera tofnav::drf tofnav::pose tofnav::segment tofnav::nav_io
       Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json TBB::tbb)
