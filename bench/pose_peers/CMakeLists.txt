# Peer comparison on real data (issue 4): tofnav match vs OpenCV's PPF3DDetector + ICP
# (surface_matching, Debian libopencv-contrib-dev). Only with -DTOFNAV_BUILD_PEERS=ON and when
# the module is found; never part of the default build.
if(NOT TOFNAV_BUILD_PEERS)
  return()
endif()
find_package(OpenCV 4.6 QUIET COMPONENTS core surface_matching)
if(NOT OpenCV_FOUND)
  message(STATUS "tofnav: OpenCV surface_matching not found; pose_peers not built")
  return()
endif()
add_executable(pose_peers pose_peers.cpp)
target_link_libraries(pose_peers PRIVATE tofnav::pose tofnav::io opencv_core opencv_surface_matching
                                         nlohmann_json::nlohmann_json tofnav_flags)
target_compile_definitions(pose_peers PRIVATE TOFNAV_DATA_DIR="${TOFNAV_DATA_DIR}")
add_dependencies(benchmarks pose_peers)
