# Tests of the net module: each fragment adds its own test binaries.
include(${CMAKE_CURRENT_SOURCE_DIR}/igtl.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/http.cmake OPTIONAL)
