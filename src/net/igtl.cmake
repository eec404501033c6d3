# The OpenIGTLink server of `tofnav serve` (libopenigtlink packs the messages; own sockets) and
# the IMAGE client source of igtl:// URIs (a sensor::FrameSource: net uses sensor, below it).
list(APPEND TOFNAV_NET_SOURCES
  igtl_client_socket.cpp
  igtl_image.cpp
  igtl_image_pairing.cpp
  igtl_image_source.cpp
  igtl_input_parser.cpp
  igtl_messages.cpp
  igtl_send_queue.cpp
  igtl_server.cpp
  igtl_socket.cpp
  igtl_source_uri.cpp)
list(APPEND TOFNAV_NET_DEPS tofnav_openigtlink tofnav::sensor Eigen3::Eigen)
