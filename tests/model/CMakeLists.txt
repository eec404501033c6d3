# The instrument model as a user brings it: winding, units, frame, hostile meshes.
tofnav_add_test(model_tests
  SOURCES orientation_test.cpp units_test.cpp cup_frame_test.cpp instrument_mesh_test.cpp
  DEPS tofnav::model tofnav::sim tofnav::io)

# Issue 22 acceptance: each mis-made mesh tracked on a simulated recording like the correct one
# (runs the real binary).
tofnav_add_test(model_tracking_tests
  SOURCES tracking_test.cpp
  DEPS tofnav::model tofnav::sim tofnav::io nlohmann_json::nlohmann_json
  LABELS slow TIMEOUT 3000)
target_compile_definitions(model_tracking_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(model_tracking_tests tofnav)

# docs/guide-own-instrument.md followed verbatim: its ```sh blocks run in order on a user mesh
# made wrong (metres, inward, tilted), with the built tofnav first on PATH.
tofnav_add_test(model_guide_tests
  SOURCES guide_test.cpp
  DEPS tofnav::model tofnav::sim tofnav::io nlohmann_json::nlohmann_json
  LABELS slow TIMEOUT 1200)
target_compile_definitions(model_guide_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>"
                           TOFNAV_GUIDE="${PROJECT_SOURCE_DIR}/docs/guide-own-instrument.md")
add_dependencies(model_guide_tests tofnav)

# `tofnav model check` end to end (runs the built binary).
tofnav_add_test(model_command_tests
  SOURCES check_command_test.cpp
  DEPS tofnav::model tofnav::sim tofnav::io nlohmann_json::nlohmann_json)
target_compile_definitions(model_command_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(model_command_tests tofnav)
