# Calibration of the ToF + colour rig: boards and their detection, intrinsics, stereo extrinsics,
# the ToF distance correction, the rig calibration file and a correcting FrameSource.
tofnav_add_module(calib
  SOURCES board.cpp detect.cpp intrinsics.cpp stereo.cpp distance_correction.cpp
          rig_calibration.cpp calibrated_source.cpp
          distance_calibration.cpp
  DEPS tofnav::sensor tofnav::camera tofnav::geometry tofnav::core Eigen3::Eigen
       opencv_core opencv_imgproc opencv_calib3d opencv_aruco
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgcodecs)
