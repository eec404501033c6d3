# serve_load: the load of the live acceptance (issue 19) against a running `tofnav serve`:
# OpenIGTLink clients on the real library and browser-like event streams. Not a Google
# Benchmark: the figures (frames processed, latency) are serve's own statistics.
add_executable(serve_load serve_load.cpp)
target_link_libraries(serve_load PRIVATE tofnav_openigtlink PkgConfig::TOFNAV_HTTPLIB
                                         nlohmann_json::nlohmann_json Threads::Threads tofnav_flags)
add_dependencies(benchmarks serve_load)
