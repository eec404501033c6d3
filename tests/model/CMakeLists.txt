# The instrument model as a user brings it: winding, units, frame, hostile meshes.
tofnav_add_test(model_tests
  SOURCES orientation_test.cpp units_test.cpp cup_frame_test.cpp instrument_mesh_test.cpp
  DEPS tofnav::model tofnav::sim tofnav::io)

# Issue 22 acceptance: each mis-made mesh tracked on a simulated recording like the correct one
# (runs the real binary), and the guide's commands.
tofnav_add_test(model_tracking_tests
  SOURCES tracking_test.cpp
  DEPS tofnav::model tofnav::sim tofnav::io nlohmann_json::nlohmann_json
  LABELS slow TIMEOUT 3000)
target_compile_definitions(model_tracking_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>"
                           TOFNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(model_tracking_tests tofnav)
