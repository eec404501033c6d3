# Tests of the OpenIGTLink server: the real library's igtl::ClientSocket is the client.
tofnav_add_test(igtl_server_tests
  SOURCES
    igtl_input_parser_test.cpp
    igtl_messages_test.cpp
    igtl_send_queue_test.cpp
    igtl_server_test.cpp
  DEPS tofnav::net tofnav_openigtlink)

# The IMAGE client source (igtl:// URIs): messages packed by the real library, a test server
# on 127.0.0.1 (igtl_image_server.hpp).
tofnav_add_test(igtl_image_tests
  SOURCES igtl_image_test.cpp igtl_image_source_test.cpp
  DEPS tofnav::net tofnav::sensor tofnav_openigtlink)

# The whole `tofnav` on an igtl:// stream against the same commands on the recording's folder.
tofnav_add_test(igtl_source_app_tests
  SOURCES igtl_source_app_test.cpp
  DEPS tofnav::net tofnav::sensor tofnav::calib tofnav_openigtlink nlohmann_json::nlohmann_json
       PkgConfig::TOFNAV_HTTPLIB
  LABELS slow TIMEOUT 1200)
target_compile_definitions(igtl_source_app_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(igtl_source_app_tests tofnav)
