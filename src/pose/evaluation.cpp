#include "pose/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tofnav::pose {

PoseError pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth,
                     const Eigen::Vector3d& axis) {
  const Eigen::Vector3d a = (estimate.linear() * axis).normalized();
  const Eigen::Vector3d b = (truth.linear() * axis).normalized();
  PoseError e;
  e.axis_deg = std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi;
  e.centre_mm = (estimate.translation() - truth.translation()).norm();
  return e;
}

void PoseEvaluation::add(TrackStatus status, const Eigen::Isometry3d& estimate,
                         const Eigen::Isometry3d* truth, double visible_fraction, double ms) {
  ++frames_;
  ms_.add(ms);
  const bool verified = status == TrackStatus::tracking;
  if (verified) ++verified_;
  if (truth == nullptr) return;
  const bool visible = visible_fraction >= params_.min_visible_fraction;
  if (visible) ++visible_;
  if (!verified) return;
  const PoseError e = pose_error(estimate, *truth);
  const bool ok = e.axis_deg <= params_.max_axis_deg && e.centre_mm <= params_.max_centre_mm;
  if (!ok) ++false_;
  if (visible) {
    if (ok) ++correct_;
    axis_deg_.add(e.axis_deg);
    centre_mm_.add(e.centre_mm);
  }
}

EvaluationReport PoseEvaluation::report() const {
  EvaluationReport r;
  r.frames = frames_;
  r.visible_frames = visible_;
  r.verified = verified_;
  r.correct = correct_;
  r.false_poses = false_;
  r.recognition_rate = visible_ > 0 ? double(correct_) / visible_ : 0.0;
  r.false_pose_rate = verified_ > 0 ? double(false_) / verified_ : 0.0;
  r.axis_error_deg = axis_deg_.stats();
  r.position_error_mm = centre_mm_.stats();
  r.ms_median = ms_.quantile(0.5);
  r.ms_p95 = ms_.quantile(0.95);
  return r;
}

}  // namespace tofnav::pose
