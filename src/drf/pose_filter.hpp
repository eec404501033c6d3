#pragma once
// Pose Kalman filter: constant velocity in position and orientation, the rotation as an error
// state on so(3) (multiplicative EKF; Markley 2003, Sola 2017 "Quaternion kinematics for the
// error-state Kalman filter"). Nominal state: position p, velocity v, orientation R, angular
// velocity w (camera frame, rad/s). Error state [dp dv dtheta dw], perturbations on the left
// as in marker_pose.hpp: R_true = exp(dtheta) R. Motion: p += v dt, R = exp(w dt) R, driven by
// white acceleration noise (spectral densities below), optionally also by the camera's own
// white angular acceleration, which turns the tool and moves it across the line of sight
// together (a hand-held camera). Measurement: a pose with a 6x6
// covariance [dp; dtheta]. Innovations beyond the chi-square gate (6 dof) are rejected as
// outliers; without accepted measurements the filter predicts with growing covariance and
// reports `lost` after `lost_after_ms`.
//
// Manoeuvres: a still tool wants little process noise (smooth output), a moving one much more
// (no lag). The process noise is scaled by an adjustable level s >= 1 (Bar-Shalom, Li &
// Kirubarajan 2001, ch. 11.2, "adjustable level process noise"), one level for translation and
// one for rotation: after each accepted measurement s <- clamp(s (NIS_3 / 3)^adaptation_gain,
// 1, max_noise_scale), NIS_3 being the normalised innovation squared of that half, so s rises
// within a frame or two when innovations are too large for the current level and falls back
// when they are consistent. A rejected measurement multiplies the level by
// `rejection_scale_step`, so a real manoeuvre is picked up by the next frame while an isolated
// outlier stays out. With `accept_manoeuvre_onset` an innovation beyond the gate is instead
// re-tested at once under the largest level and rejected only when even that cannot explain it
// (no frame of lag at a manoeuvre onset, but a weaker outlier gate: for trackers that deliver
// no outliers, e.g. a commercial optical tracker's tool poses).

#include <optional>

#include <Eigen/Geometry>

#include "core/track_status.hpp"
#include "drf/measured_marker.hpp"

namespace tofnav::drf {

// The system-wide status (core/track_status.hpp): tracking = a measurement was accepted in
// this frame; unverified = predicted through an occlusion or a rejected measurement (never show
// as current); lost = no accepted measurement for longer than lost_after_ms, or never started.
using TrackStatus = tofnav::TrackStatus;

struct PoseFilterParams {
  /// White-noise acceleration spectral density, mm^2/s^3 (sigma of the velocity change over one
  /// second, squared). 1e4 suits a hand-held camera or a tool moved by hand.
  double acceleration_density = 1.0e4;
  /// White-noise angular acceleration spectral density, rad^2/s^3.
  double angular_acceleration_density = 1.0;
  /// White-noise angular acceleration of the camera itself (rad^2/s^3; 0: a fixed camera).
  /// A camera turning by dw about its own centre turns every tool by -dw and moves it by
  /// p x dw (p: the tool's position in the camera), so this noise enters rotation and
  /// translation correlated (see propagate): a hand-held camera's shake, which moves a tool
  /// 800 mm away by 14 mm per degree, is then seen in the precisely measured translation and
  /// tells the filter about the rotation as well.
  double camera_angular_acceleration_density = 0.0;
  /// Largest process-noise level s (see above); 1 disables the adaptation.
  double max_noise_scale = 1.0e4;
  /// Exponent of the level update; 0 keeps s = 1.
  double adaptation_gain = 0.5;
  /// Factor on the level after a gated-out measurement.
  double rejection_scale_step = 10.0;
  /// Re-test an innovation beyond the gate at the largest level before rejecting it.
  bool accept_manoeuvre_onset = false;
  /// Innovation gate: reject when the Mahalanobis distance^2 exceeds the chi-square quantile of
  /// this probability, 6 dof.
  double gate_probability = 0.9999;
  /// After this many consecutive gated-out measurements the filter restarts from the next one
  /// (the tool really moved: a bumped DRF must not lock the filter out forever).
  int restart_after_rejections = 5;
  double lost_after_ms = 500.0;              ///< no accepted measurement for longer than this: lost
  double initial_velocity_sd = 200.0;        ///< mm/s, at (re)start
  double initial_angular_velocity_sd = 1.0;  ///< rad/s, at (re)start
  double max_step_ms = 1000.0;               ///< larger time steps restart the filter
};

struct PoseEstimate {
  TrackStatus status = TrackStatus::lost;
  double t_ms = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();      ///< filtered tool -> camera
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          ///< mm/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< rad/s, camera frame
  Matrix6d covariance = Matrix6d::Zero();                      ///< of the pose, [dp; dtheta]
  bool measurement_accepted = false;
  bool restarted = false;  ///< (re)initialised from this frame's measurement
  double nis = 0.0;        ///< normalised innovation squared of this frame's measurement
  double ms_since_measurement = 0.0;
  double noise_scale = 1.0;           ///< translation process-noise level s used for this frame
  double rotation_noise_scale = 1.0;  ///< rotation process-noise level used for this frame
};

class PoseFilter {
 public:
  explicit PoseFilter(const PoseFilterParams& params = {});

  /// Advance to t_ms and fuse a measured pose (tool -> camera) with its covariance.
  PoseEstimate update(double t_ms, const Eigen::Isometry3d& measured, const Matrix6d& covariance);
  /// Advance to t_ms without a measurement.
  PoseEstimate predict(double t_ms);
  void reset();
  bool initialised() const { return initialised_; }

  using Matrix12d = Eigen::Matrix<double, 12, 12>;
  const Matrix12d& state_covariance() const { return p_; }

 private:
  void propagate(double t_ms, const Eigen::Vector2d& noise_scale);
  void start(double t_ms, const Eigen::Isometry3d& measured, const Matrix6d& covariance);
  PoseEstimate estimate() const;

  PoseFilterParams params_;
  double gate_ = 0.0;
  bool initialised_ = false;
  double t_ms_ = 0.0, last_measurement_ms_ = 0.0;
  int rejections_ = 0;
  Eigen::Vector3d p_pos_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero(),
                  w_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r_ = Eigen::Matrix3d::Identity();
  Matrix12d p_ = Matrix12d::Identity();
  TrackStatus status_ = TrackStatus::lost;
  bool accepted_ = false, restarted_ = false;
  double nis_ = 0.0;
  Eigen::Vector2d noise_scale_ = Eigen::Vector2d::Ones();  ///< translation, rotation
  Eigen::Vector2d used_scale_ = Eigen::Vector2d::Ones();
};

}  // namespace tofnav::drf
