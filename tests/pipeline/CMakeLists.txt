tofnav_add_test(pipeline_tests
  SOURCES acquisition_gate_test.cpp frame_loop_test.cpp navigation_run_test.cpp fault_injection_test.cpp
          instrument_checks_test.cpp
          live_source_test.cpp params_json_test.cpp
  DEPS tofnav::pipeline tofnav::nav_io nlohmann_json::nlohmann_json)

# The confirmation of a first acquisition on a short simulated lab scene (simulator in process).
tofnav_add_test(acquisition_tests
  SOURCES acquisition_test.cpp
  DEPS tofnav::pipeline tofnav::sim
  LABELS slow)

# A still impactor refused by a check is not learnt as static scene (scenario in process).
tofnav_add_test(background_hold_tests
  SOURCES background_hold_test.cpp
  DEPS tofnav::pipeline tofnav::sim tofnav::drf
  LABELS slow)

# `tofnav navigate` under SIGKILL: runs the real binary on a simulated recording.
tofnav_add_test(navigate_kill_tests
  SOURCES navigate_kill_test.cpp
  DEPS tofnav::nav_io nlohmann_json::nlohmann_json
  LABELS acceptance TIMEOUT 3000)
target_compile_definitions(navigate_kill_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(navigate_kill_tests tofnav)

# Issue 6 acceptance: the thr scene navigated end to end (simulator in process).
tofnav_add_test(thr_acceptance_tests
  SOURCES thr_acceptance_test.cpp
  DEPS tofnav::pipeline tofnav::sim tofnav::calib nlohmann_json::nlohmann_json
  LABELS acceptance TIMEOUT 3000)

# `tofnav track`: reference DRF and impactor_to_reference in its JSON lines and report.
tofnav_add_test(track_command_tests
  SOURCES track_command_test.cpp
  DEPS nlohmann_json::nlohmann_json Eigen3::Eigen
  LABELS slow)
target_compile_definitions(track_command_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(track_command_tests tofnav)

# Issue 24: an Azure Kinect .mkv made from a recording gives the folder's frames, track and
# navigate results.
tofnav_add_test(mkv_replay_tests
  SOURCES mkv_replay_test.cpp
  DEPS tofnav::sensor tofnav::calib nlohmann_json::nlohmann_json
  LABELS slow)
target_compile_definitions(mkv_replay_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(mkv_replay_tests tofnav)

# The model cache of `tofnav match` on the UWA parasaurolophus (real data).
tofnav_add_test(model_cache_tests
  SOURCES model_cache_test.cpp
  DEPS tofnav::pipeline tofnav::io)

# Issue 21: the DRF knocked on the bone mid-navigation, detected and shown (simulator in process).
tofnav_add_test(drf_knock_tests
  SOURCES drf_knock_test.cpp
  DEPS tofnav::pipeline tofnav::sim nlohmann_json::nlohmann_json
  LABELS acceptance TIMEOUT 3000)
