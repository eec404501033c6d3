# The HTTP server of the browser view (cpp-httplib): its page from web/, embedded at build time.
set(_tofnav_web "${CMAKE_CURRENT_SOURCE_DIR}/web")
set(_tofnav_page_cpp "${CMAKE_CURRENT_BINARY_DIR}/http_page_data.cpp")
add_custom_command(OUTPUT "${_tofnav_page_cpp}"
  COMMAND "${CMAKE_COMMAND}" "-DWEB_DIR=${_tofnav_web}" "-DOUTPUT=${_tofnav_page_cpp}"
          -P "${_tofnav_web}/embed.cmake"
  DEPENDS "${_tofnav_web}/embed.cmake" "${_tofnav_web}/index.html" "${_tofnav_web}/view.css"
          "${_tofnav_web}/view.js"
  COMMENT "Embedding the browser view's page")
list(APPEND TOFNAV_NET_SOURCES http_server.cpp http_state_board.cpp http_image_board.cpp
     http_png.cpp "${_tofnav_page_cpp}")
list(APPEND TOFNAV_NET_DEPS PkgConfig::TOFNAV_HTTPLIB nlohmann_json::nlohmann_json)
list(APPEND TOFNAV_NET_PRIVATE_DEPS PNG::PNG)
