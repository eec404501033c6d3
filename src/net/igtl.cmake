# The OpenIGTLink server of `tofnav serve` (libopenigtlink packs the messages; own sockets).
list(APPEND TOFNAV_NET_SOURCES
  igtl_input_parser.cpp
  igtl_messages.cpp
  igtl_send_queue.cpp
  igtl_server.cpp
  igtl_socket.cpp)
list(APPEND TOFNAV_NET_DEPS tofnav_openigtlink Eigen3::Eigen)
