# The `tofnav` command line: one file per subcommand under tofnav/commands/, each registering
# itself (command.hpp); main.cpp knows none of them by name.
execute_process(COMMAND git -C "${PROJECT_SOURCE_DIR}" rev-parse --short HEAD
                OUTPUT_VARIABLE TOFNAV_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT TOFNAV_GIT_HASH)
  set(TOFNAV_GIT_HASH "unknown")
endif()
configure_file(tofnav/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/version.hpp" @ONLY)

file(GLOB TOFNAV_COMMAND_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tofnav/commands/*.cpp")
add_executable(tofnav tofnav/main.cpp tofnav/command.cpp ${TOFNAV_COMMAND_SOURCES})
target_include_directories(tofnav PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/tofnav"
                                          "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(TOFNAV_APP_LIBS CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
foreach(module IN LISTS TOFNAV_MODULES)
  if(TARGET tofnav_${module})
    list(APPEND TOFNAV_APP_LIBS tofnav::${module})
  endif()
endforeach()
target_link_libraries(tofnav PRIVATE ${TOFNAV_APP_LIBS} tofnav_flags)
# The commands' own namespaces (command.hpp) let them share unity batches.
tofnav_unity_build(tofnav)
