#pragma once
// The Azure Kinect raw calibration JSON (the device's calibration blob, as parsed by the SDK's
// src/calibration/calibration.c) and its depth camera as a tofnav PinholeCamera.
//
// The raw intrinsics are normalised by the sensor size with (0, 0) at the corner of the top-left
// pixel; a depth mode bins and crops the 1024x1024 sensor (SDK, transformation.c):
//   c_px = c_norm * binned_size - crop_offset - 0.5,  f_px = f_norm * binned_size.
// The lens model is "rational 6KT" (OpenCV's rational model with a centre of distortion
// codx, cody and tangential terms without OpenCV's factor 2) or Brown-Conrady. tofnav cameras
// hold Brown-Conrady k1 k2 p1 p2 k3 only, so the rational model is approximated by a linear
// least-squares fit of k1 k2 p1 p2 k3 (with a common focal scale and a principal point shift)
// to the SDK's projection over the pixels of the mode inside the lens' metric radius; the fit's
// residuals are returned with the camera.

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

#include "camera/pinhole.hpp"
#include "core/result.hpp"

namespace tofnav::sensor {

/// One camera of the raw calibration, parameters in the SDK's order and units.
struct AzureIntrinsics {
  std::string model_type;  ///< "CALIBRATION_LensDistortionModelRational6KT" or "...BrownConrady"
  int sensor_width = 0, sensor_height = 0;  ///< px of the raw calibration (1024x1024 for depth)
  double cx = 0, cy = 0, fx = 0, fy = 0;    ///< normalised by the sensor size, corner origin
  double k1 = 0, k2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;
  double codx = 0, cody = 0;  ///< centre of distortion, normalised image plane
  double p1 = 0, p2 = 0;
  double metric_radius = 0;  ///< largest normalised radius the model is valid at; 0 = none
  bool rational() const;
};

/// The depth camera ("CALIBRATION_CameraPurposeDepth") of a raw calibration file.
Result<AzureIntrinsics> read_azure_depth_intrinsics(const std::filesystem::path& path);
/// The same from the file's text (e.g. the calibration.json attachment of a recording);
/// `origin` names it in errors.
Result<AzureIntrinsics> parse_azure_depth_intrinsics(const std::string& text,
                                                     const std::string& origin);
/// True when the file looks like an Azure Kinect raw calibration (has "CalibrationInformation").
bool is_azure_calibration(const std::filesystem::path& path);

/// The SDK's camera for one depth mode: pixel intrinsics, the SDK's own projection.
class AzureModeCamera {
 public:
  /// Modes of the 1024x1024 sensor: 1024x1024 (WFOV unbinned), 512x512 (WFOV 2x2 binned),
  /// 640x576 (NFOV unbinned), 320x288 (NFOV 2x2 binned); else an Error.
  static Result<AzureModeCamera> for_mode(const AzureIntrinsics& raw, int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  /// Normalised undistorted (x/z, y/z) -> pixel; false outside the metric radius.
  bool project(const Eigen::Vector2d& xy, Eigen::Vector2d& pixel) const;
  /// Pixel -> normalised undistorted (x/z, y/z) by Gauss-Newton on project(), as the SDK does;
  /// false where it does not converge or leaves the metric radius.
  bool unproject(const Eigen::Vector2d& pixel, Eigen::Vector2d& xy) const;
  /// d pixel / d xy at `xy` (numerical); NaN outside the metric radius.
  Eigen::Matrix2d jacobian(const Eigen::Vector2d& xy) const;
  const AzureIntrinsics& pixel_params() const { return p_; }

 private:
  AzureIntrinsics p_;  ///< cx cy fx fy in pixels of the mode
  int width_ = 0, height_ = 0;
};

struct AzureCameraFit {
  camera::PinholeCamera camera;   ///< Brown-Conrady approximation for the mode
  int samples = 0;                ///< pixels used (inside the metric radius)
  double rms_px = 0, max_px = 0;  ///< |camera.project - SDK project| over those pixels
  /// |camera.ray - SDK unproject| in pixels (x fx, y fy): what back-projection sees.
  double ray_rms_px = 0, ray_max_px = 0;
};

/// Fits Brown-Conrady k1 k2 p1 p2 k3 to the SDK model for the mode of `width` x `height`,
/// minimising the ray error (default) or the projection error in pixels.
Result<AzureCameraFit> fit_azure_depth_camera(const AzureIntrinsics& raw, int width, int height,
                                              bool ray_weighted = true);

}  // namespace tofnav::sensor
