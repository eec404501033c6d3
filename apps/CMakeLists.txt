# The `tofnav` command line: one file per subcommand under tofnav/commands/, each registering
# itself (command.hpp); main.cpp knows none of them by name.
# version.hpp carries the commit the binary was built from: regenerated on every build (not
# only at configure time), rewritten only when the commit changed.
set(TOFNAV_VERSION_HEADER "${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp")
add_custom_target(tofnav_version
  COMMAND "${CMAKE_COMMAND}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
          "-DIN=${CMAKE_CURRENT_SOURCE_DIR}/tofnav/version.hpp.in" "-DOUT=${TOFNAV_VERSION_HEADER}"
          "-DPROJECT_VERSION=${PROJECT_VERSION}" -P "${PROJECT_SOURCE_DIR}/cmake/GitVersion.cmake"
  BYPRODUCTS "${TOFNAV_VERSION_HEADER}"
  COMMENT "tofnav: version header"
  VERBATIM)

file(GLOB TOFNAV_COMMAND_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tofnav/commands/*.cpp")
add_executable(tofnav tofnav/main.cpp tofnav/command.cpp tofnav/log.cpp tofnav/progress.cpp
               tofnav/json_output.cpp
               ${TOFNAV_COMMAND_SOURCES})
target_include_directories(tofnav PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/tofnav"
                                          "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(TOFNAV_APP_LIBS CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
foreach(module IN LISTS TOFNAV_MODULES)
  if(TARGET tofnav_${module})
    list(APPEND TOFNAV_APP_LIBS tofnav::${module})
  endif()
endforeach()
target_link_libraries(tofnav PRIVATE ${TOFNAV_APP_LIBS} tofnav_flags)
add_dependencies(tofnav tofnav_version)
# The commands' own namespaces (command.hpp) let them share unity batches.
tofnav_unity_build(tofnav)
