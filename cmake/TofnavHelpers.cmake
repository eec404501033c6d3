# Shared flags for tofnav's own targets: warnings are errors; optional sanitizers.
add_library(tofnav_flags INTERFACE)
target_compile_options(tofnav_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                              -Wnon-virtual-dtor -Werror)
if(TOFNAV_SANITIZE)
  target_compile_options(tofnav_flags INTERFACE -fsanitize=address,undefined
                                                -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(tofnav_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(tofnav_flags INTERFACE TOFNAV_SANITIZED=1)
endif()

# Debug information of RelWithDebInfo (the default build): full -g costs a third of the compile
# time and makes the app 300 MB; line tables (-g1) still give backtraces with file and line
# (sanitizer reports, gdb `bt`) but no local variables. Debug builds keep full -g.
set(TOFNAV_DEBUG_INFO "lines" CACHE STRING
    "Debug information of RelWithDebInfo builds: lines (-g1), full (-g) or none (-g0)")
set_property(CACHE TOFNAV_DEBUG_INFO PROPERTY STRINGS lines full none)
if(TOFNAV_DEBUG_INFO STREQUAL "lines")
  target_compile_options(tofnav_flags INTERFACE $<$<CONFIG:RelWithDebInfo>:-g1>)
elseif(TOFNAV_DEBUG_INFO STREQUAL "none")
  target_compile_options(tofnav_flags INTERFACE $<$<CONFIG:RelWithDebInfo>:-g0>)
elseif(NOT TOFNAV_DEBUG_INFO STREQUAL "full")
  message(FATAL_ERROR "TOFNAV_DEBUG_INFO must be lines, full or none, not '${TOFNAV_DEBUG_INFO}'")
endif()

# tofnav_add_module(NAME SOURCES a.cpp b.cpp DEPS tofnav::x Eigen3::Eigen ...)
# A static library per module; headers beside the sources, included as "<module>/<file>.hpp".
function(tofnav_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(tofnav_${name} STATIC ${ARG_SOURCES})
    target_include_directories(tofnav_${name} PUBLIC "${PROJECT_SOURCE_DIR}/src")
    target_link_libraries(tofnav_${name} PUBLIC ${ARG_DEPS} PRIVATE tofnav_flags ${ARG_PRIVATE_DEPS})
  else()
    add_library(tofnav_${name} INTERFACE)
    target_include_directories(tofnav_${name} INTERFACE "${PROJECT_SOURCE_DIR}/src")
    target_link_libraries(tofnav_${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(tofnav::${name} ALIAS tofnav_${name})
endfunction()

# tofnav_add_test(NAME SOURCES a.cpp DEPS tofnav::x [LABELS slow])
# A GoogleTest binary whose cases ctest discovers one by one.
function(tofnav_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} tofnav_test_support GTest::gtest GTest::gmock
                                        GTest::gtest_main tofnav_flags)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${ARG_TIMEOUT}
                       LABELS "${ARG_LABELS}")
endfunction()

if(TOFNAV_BUILD_TESTS)
  include(GoogleTest)
  add_library(tofnav_test_support INTERFACE)
  target_include_directories(tofnav_test_support INTERFACE "${PROJECT_SOURCE_DIR}/tests")
  target_compile_definitions(tofnav_test_support INTERFACE
      TOFNAV_DATA_DIR="${TOFNAV_DATA_DIR}"
      TOFNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      TOFNAV_BINARY_DIR="${PROJECT_BINARY_DIR}")
endif()
