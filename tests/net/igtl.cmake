# Tests of the OpenIGTLink server: the real library's igtl::ClientSocket is the client.
tofnav_add_test(igtl_server_tests
  SOURCES
    igtl_input_parser_test.cpp
    igtl_messages_test.cpp
    igtl_send_queue_test.cpp
    igtl_server_test.cpp
  DEPS tofnav::net tofnav_openigtlink)
