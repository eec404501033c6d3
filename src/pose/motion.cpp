#include "pose/motion.hpp"

#include <algorithm>

namespace tofnav::pose {

Eigen::Isometry3d extrapolate(const Model& model, const Eigen::Isometry3d& previous,
                              const Eigen::Isometry3d& last, double s) {
  const Eigen::Vector3d c_prev = previous * model.centre, c_last = last * model.centre;
  const Eigen::AngleAxisd delta(last.linear() * previous.linear().transpose());
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(delta.angle() * s, delta.axis()).toRotationMatrix() * last.linear();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = c_last + s * (c_last - c_prev) - r * model.centre;
  return out;
}

std::vector<Eigen::Isometry3d> MotionMemory::predictions(
    const Model& model, double t_ms, const std::optional<Eigen::Isometry3d>& hint) const {
  std::vector<Eigen::Isometry3d> out;
  if (hint) out.push_back(*hint);
  if (last_ && previous_ && last_t_ms_ > previous_t_ms_) {
    const double s = std::clamp((t_ms - last_t_ms_) / (last_t_ms_ - previous_t_ms_), 0.0, 3.0);
    out.push_back(extrapolate(model, *previous_, *last_, s));
  }
  if (last_) out.push_back(*last_);
  return out;
}

void MotionMemory::remember(const Eigen::Isometry3d& pose, double t_ms, bool detected) {
  if (detected) {
    previous_.reset();
  } else {
    previous_ = last_;
    previous_t_ms_ = last_t_ms_;
  }
  last_ = pose;
  last_t_ms_ = t_ms;
}

}  // namespace tofnav::pose
