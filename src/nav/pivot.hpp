#pragma once
// Pivot calibration of a pointer tip: the tip rests in a divot while the pointer pivots about
// it, so for every pose (R_i, t_i) of the pointer's markers in the reference frame
//   R_i t_tip + t_i = p_pivot   <=>   [R_i | -I] [t_tip; p_pivot] = -t_i,
// solved in the least-squares sense over all poses (the classic formulation; see e.g. Yaniv,
// "Which pivot calibration?", Proc. SPIE 9415, 2015). The residual per pose is
// |R_i t_tip + t_i - p_pivot|.

#include <span>
#include <string>

#include <Eigen/Geometry>

#include "nav/cup_angles.hpp"

namespace tofnav::nav {

struct PivotParams {
  int min_samples = 20;
  /// The shaft (marker origin -> tip) must sweep a cone whose largest angle to the first pose
  /// reaches this (rad): a pivoting motion of a few degrees leaves the tip along the shaft
  /// poorly determined. Spinning about the shaft does not count.
  double min_rotation_range = radians(20.0);
  /// Reject when the rotations barely span two axes: smallest / largest singular value of the
  /// stacked system below this.
  double min_conditioning = 1e-3;
};

struct PivotCalibration {
  bool ok = false;
  std::string problem;                                           ///< why not ok
  Eigen::Vector3d tip_in_marker = Eigen::Vector3d::Zero();       ///< t_tip, pointer frame, mm
  Eigen::Vector3d pivot_in_reference = Eigen::Vector3d::Zero();  ///< p_pivot, mm
  double rms = 0.0;                                              ///< RMS residual, mm
  double max_residual = 0.0;                                     ///< mm
  double rotation_range = 0.0;                                   ///< rad, cone swept by the shaft
  int samples = 0;
  /// Standard uncertainty of tip_in_marker from the fit itself (mm): the residual's variance
  /// per coordinate times the tip block of the inverse normal matrix.
  double tip_sigma = 0.0;
  /// RMS residual the tracked poses' own uncertainty predicts (mm, expected_pivot_rms); 0 when
  /// no uncertainty was given.
  double expected_rms = 0.0;
};

/// Variance (mm^2, trace of the covariance) of the tip `tip_in_marker` expressed in the
/// reference frame, from the filtered pointer and reference poses in the camera and their
/// covariances [dp; dtheta] (perturbation on the left, camera frame, as drf/pose_filter.hpp):
/// x = R m + p moves by dp - [R m]x dtheta.
double tip_variance(const Eigen::Isometry3d& pointer_to_camera,
                    const Eigen::Matrix<double, 6, 6>& pointer_covariance,
                    const Eigen::Isometry3d& reference_to_camera,
                    const Eigen::Matrix<double, 6, 6>& reference_covariance,
                    const Eigen::Vector3d& tip_in_marker);

/// The RMS residual of a pivot fit over poses whose tip variances are `tip_variances` when the
/// tip stayed in the divot: E[sum r^2] = (3n - 6) / (3n) sum sigma_i^2 (6 unknowns).
double expected_pivot_rms(std::span<const double> tip_variances);

/// Whether the fit's residual is explained by the poses' measured uncertainty: rms^2 within
/// the 99 % chi-square bound with 3n - 6 degrees of freedom (Wilson-Hilferty), scaled by
/// expected_rms^2. False without expected_rms. A larger residual means the tip slipped or a
/// pose is wrong, whatever the sensor.
bool residual_explained_by_noise(const PivotCalibration& c);

/// Acceptance of a pivot calibration: ok, and its residual within `max_rms` (mm) or explained
/// by the measured uncertainty of the poses (a noisier sensor gives a larger residual for the
/// same tip; tip_sigma then says how well the tip is known). "" when accepted, else why not.
std::string pivot_rejection(const PivotCalibration& c, double max_rms);

/// `pointer_to_reference`: poses of the pointer's marker frame during the pivoting motion.
PivotCalibration calibrate_pivot(std::span<const Eigen::Isometry3d> pointer_to_reference,
                                 const PivotParams& params = {});

}  // namespace tofnav::nav
