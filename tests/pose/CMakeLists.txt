tofnav_add_test(pose_tests
  SOURCES normals_test.cpp icp_test.cpp
  DEPS tofnav::pose)
# Unorganised clouds: kd-tree, normals, real data (PCL milk, UWA rs1).
tofnav_add_test(pose_cloud_tests
  SOURCES cloud_match_test.cpp
  DEPS tofnav::pose tofnav::io)
if(TARGET tofnav_sim)
  tofnav_add_test(pose_sim_tests
    SOURCES detection_test.cpp
    DEPS tofnav::pose tofnav::sim)
  tofnav_add_test(pose_acceptance_tests
    SOURCES acceptance_test.cpp
    DEPS tofnav::pose tofnav::sim
    LABELS acceptance)
endif()
