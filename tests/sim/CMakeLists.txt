tofnav_add_test(sim_tests
  SOURCES tof_model_test.cpp plane_test.cpp noise_test.cpp edges_test.cpp markers_test.cpp
          truth_test.cpp determinism_test.cpp scenario_test.cpp color_test.cpp surgical_test.cpp
          record_test.cpp checker_test.cpp adaptive_test.cpp
          artefacts_none_test.cpp artefacts_test.cpp ambient_test.cpp
          multipath_test.cpp materials_test.cpp motion_test.cpp thr_or_test.cpp
          atlas_subject_test.cpp lab_blocks_test.cpp
  DEPS tofnav::sim TBB::tbb)
target_include_directories(sim_tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")

# Not a test: writes 8-bit previews of scenes for a person to look at.
add_executable(sim_preview preview_main.cpp)
target_link_libraries(sim_preview PRIVATE tofnav::sim opencv_core opencv_imgcodecs opencv_imgproc tofnav_flags)
