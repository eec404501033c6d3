# Tests of the `tofnav` app as a whole process, against real peers (the OpenIGTLink library's
# own client, a browser).
tofnav_add_test(serve_tests
  SOURCES serve_test.cpp
  DEPS tofnav_openigtlink nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads
  LABELS slow TIMEOUT 1200)
target_compile_definitions(serve_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(serve_tests tofnav)
