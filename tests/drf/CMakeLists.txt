tofnav_add_test(drf_tests
  SOURCES marker_geometry_test.cpp chi_square_test.cpp correspondence_test.cpp
          pose_filter_test.cpp detection_test.cpp model_fit_test.cpp anchor_check_test.cpp
  DEPS tofnav::drf tofnav_rapidcheck)
tofnav_add_test(drf_plus_tests
  SOURCES plus_sequence_test.cpp plus_filter_test.cpp plus_registration_test.cpp
  DEPS tofnav::drf tofnav::io)
# The simulator-based acceptance runs only once the simulator module is in the build.
if(TARGET tofnav_sim)
  tofnav_add_test(drf_sim_acceptance_tests
    SOURCES sim_acceptance_test.cpp
    DEPS tofnav::drf tofnav::sim
    LABELS acceptance)
endif()
