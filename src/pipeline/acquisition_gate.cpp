#include "pipeline/acquisition_gate.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/rotation.hpp"

namespace tofnav::pipeline {

AcquisitionGate::Verdict AcquisitionGate::judge(const Eigen::Vector3d& axis, double t_ms,
                                                bool gated, double score, double support_share,
                                                bool tracker_confirmed) {
  const auto degrees_from = [&](const Eigen::Vector3d& other) {
    return geometry::angle_between(axis, other) * 180.0 / M_PI;
  };
  Verdict v;
  // The motion gate: no hand turns the cup faster than this.
  if (gated && config_.max_turn_rate_deg_s > 0 && taken_axis_) {
    v.axis_step_deg = degrees_from(*taken_axis_);
    const double allowed = config_.gate_margin_deg +
                           config_.max_turn_rate_deg_s * std::max(0.0, t_ms - taken_t_ms_) / 1000.0;
    if (*v.axis_step_deg > allowed) {
      v.refused = kTurnRate;
      previous_axis_.reset();
      return v;
    }
  }
  // Confirmation by the previous frame's pose: what a navigation display may show.
  const double dt = t_ms - previous_t_ms_;
  const bool agrees = config_.confirm_step_deg <= 0 ||
                      (previous_axis_ && dt > 0 && dt <= config_.confirm_max_gap_ms &&
                       degrees_from(*previous_axis_) <=
                           config_.confirm_step_deg + config_.confirm_rate_deg_s * dt / 1000.0);
  v.confirmed = agrees && support_share >= config_.min_shown_support_share;
  // Not yet confirmed, and weak: not taken, and it confirms nothing (two weak detections of a
  // cup cut by the image border agree on a pose 10-14 deg off). (A pose the tracker confirmed
  // over frames itself is not weak: the frames before agreed with it.)
  if (!agrees && !tracker_confirmed && score < config_.acquire_min_score) {
    v.refused = kWeak;  // (not confirmed: it agrees with nothing)
    previous_axis_.reset();
    return v;
  }
  previous_axis_ = axis;
  previous_t_ms_ = t_ms;
  // What the gate measures from: a pose taken, never one refused (a weak acquisition 50 deg
  // off, taken as the gate's axis, refused the true pose found after it as a turn too fast).
  if (gated) {
    taken_axis_ = axis;
    taken_t_ms_ = t_ms;
  }
  return v;
}

}  // namespace tofnav::pipeline
