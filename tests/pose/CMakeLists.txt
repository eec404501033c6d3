tofnav_add_test(pose_tests
  SOURCES normals_test.cpp icp_test.cpp render_test.cpp temporal_test.cpp mixed_pixels_test.cpp
          stages_test.cpp evaluation_test.cpp
  DEPS tofnav::pose)
# Unorganised clouds: kd-tree, normals, real data (PCL milk, UWA rs1).
tofnav_add_test(pose_cloud_tests
  SOURCES cloud_match_test.cpp flat_tables_test.cpp
  DEPS tofnav::pose tofnav::io TBB::tbb)
if(TARGET tofnav_sim)
  tofnav_add_test(pose_sim_tests
    SOURCES detection_test.cpp noisy_depth_test.cpp stage_frames_test.cpp
    DEPS tofnav::pose tofnav::sim)
  tofnav_add_test(pose_acceptance_tests
    SOURCES acceptance_test.cpp
    DEPS tofnav::pose tofnav::sim tofnav::calib nlohmann_json::nlohmann_json
    LABELS acceptance)
endif()

# `tofnav match` end to end (runs the built binary).
tofnav_add_test(pose_match_command_tests SOURCES match_command_test.cpp params_command_test.cpp
  DEPS nlohmann_json::nlohmann_json)
add_dependencies(pose_match_command_tests tofnav)
target_compile_definitions(pose_match_command_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
