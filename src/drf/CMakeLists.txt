# Dynamic reference frame: marker geometry, detection, correspondence, pose, Kalman filter.
tofnav_add_module(drf
  SOURCES marker_geometry.cpp marker_geometry_io.cpp chi_square.cpp marker_pose.cpp
          correspondence.cpp pose_filter.cpp blob_detection.cpp marker_centers.cpp tracker.cpp
          pose_error.cpp plate_fit.cpp model_fit.cpp anchor_check.cpp landmark_pivots.cpp
  DEPS tofnav::camera tofnav::geometry tofnav::core Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
