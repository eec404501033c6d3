# File formats at the edge: meshes and clouds (PLY, STL, VTK, PCD), tracker recordings.
file(GLOB TOFNAV_IO_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
if(TOFNAV_IO_SOURCES)
  tofnav_add_module(io SOURCES ${TOFNAV_IO_SOURCES}
    DEPS tofnav::geometry tofnav::core Eigen3::Eigen
    PRIVATE_DEPS nlohmann_json::nlohmann_json liblzf::liblzf)
endif()
