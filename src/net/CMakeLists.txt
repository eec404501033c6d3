# net: the outputs of `tofnav serve` to the outside world: an OpenIGTLink server (igtl.cmake)
# and the HTTP server of the browser view (http.cmake). Each fragment appends its own sources.
set(TOFNAV_NET_SOURCES "")
set(TOFNAV_NET_DEPS tofnav::core Threads::Threads)
set(TOFNAV_NET_PRIVATE_DEPS nlohmann_json::nlohmann_json)
include(${CMAKE_CURRENT_SOURCE_DIR}/igtl.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/http.cmake OPTIONAL)
if(TOFNAV_NET_SOURCES)
  tofnav_add_module(net SOURCES ${TOFNAV_NET_SOURCES} DEPS ${TOFNAV_NET_DEPS}
                    PRIVATE_DEPS ${TOFNAV_NET_PRIVATE_DEPS})
endif()
