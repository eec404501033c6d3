# Every third-party package of the default build, found once (DEPENDENCIES.md).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(embree 3 REQUIRED)
find_package(SQLite3 REQUIRED)
# PCD binary_compressed (src/io/lzf.cpp): Debian liblzf-dev.
find_package(liblzf CONFIG REQUIRED)
find_package(Threads REQUIRED)
if(TOFNAV_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_path(RAPIDCHECK_INCLUDE_DIR rapidcheck.h)
  find_library(RAPIDCHECK_LIBRARY rapidcheck)
  if(RAPIDCHECK_INCLUDE_DIR AND RAPIDCHECK_LIBRARY)
    add_library(tofnav_rapidcheck INTERFACE IMPORTED)
    target_include_directories(tofnav_rapidcheck INTERFACE "${RAPIDCHECK_INCLUDE_DIR}")
    target_link_libraries(tofnav_rapidcheck INTERFACE "${RAPIDCHECK_LIBRARY}")
  else()
    message(FATAL_ERROR "rapidcheck not found (Debian librapidcheck-dev)")
  endif()
endif()
if(TOFNAV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# OpenIGTLink 1.11 (Debian libopenigtlink-dev): its config sets variables only. Wrapped in our
# own target; its USE_FILE is not included (it rewrites the global compile flags).
find_package(OpenIGTLink REQUIRED NO_MODULE PATHS /usr/lib/openigtlink)
find_library(TOFNAV_OPENIGTLINK_LIBRARY OpenIGTLink HINTS ${OpenIGTLink_LIBRARY_DIRS} REQUIRED)
add_library(tofnav_openigtlink INTERFACE IMPORTED)
target_include_directories(tofnav_openigtlink SYSTEM INTERFACE ${OpenIGTLink_INCLUDE_DIRS})
target_link_libraries(tofnav_openigtlink INTERFACE "${TOFNAV_OPENIGTLINK_LIBRARY}" Threads::Threads)

# cpp-httplib 0.11 (Debian libcpp-httplib-dev), the compiled library: its pkg-config flags
# (OpenSSL, zlib, brotli support) must match the ones the library was built with.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOFNAV_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# FFmpeg 5.1 (Debian libavformat-dev, libavcodec-dev, libavutil-dev): Azure Kinect / Femto .mkv
# recordings (src/sensor/mkv_*). OpenNI2 2.2 (Debian libopenni2-dev): openni2:// devices and
# .oni files (src/sensor/openni2_*).
pkg_check_modules(TOFNAV_LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
pkg_check_modules(TOFNAV_OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
