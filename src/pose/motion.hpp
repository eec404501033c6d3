#pragma once
// Stage "remember": the verified poses of the last frames and the predictions they give for
// the next (the last pose, and a constant-velocity extrapolation from the two before).

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "pose/model.hpp"

namespace tofnav::pose {

/// Constant-velocity extrapolation of the model centre and orientation by `s` steps.
Eigen::Isometry3d extrapolate(const Model& model, const Eigen::Isometry3d& previous,
                              const Eigen::Isometry3d& last, double s);

class MotionMemory {
 public:
  /// The poses to track from at `t_ms`, the first tried first: `hint` (from elsewhere), the
  /// extrapolation (up to 3 frame intervals ahead), the last pose.
  std::vector<Eigen::Isometry3d> predictions(const Model& model, double t_ms,
                                             const std::optional<Eigen::Isometry3d>& hint) const;
  /// A pose verified at `t_ms`; `detected`: found from scratch (no velocity from the last).
  void remember(const Eigen::Isometry3d& pose, double t_ms, bool detected);
  /// A frame without a verified pose: no velocity across the gap, the last pose kept.
  void gap() { previous_.reset(); }
  /// A pose was verified within `window_ms` before `t_ms`.
  bool seen_within(double t_ms, double window_ms) const {
    return last_ && t_ms - last_t_ms_ <= window_ms;
  }
  void forget() {
    last_.reset();
    previous_.reset();
  }

 private:
  std::optional<Eigen::Isometry3d> last_;      ///< last verified pose
  std::optional<Eigen::Isometry3d> previous_;  ///< the verified pose before it
  double last_t_ms_ = 0, previous_t_ms_ = 0;
};

}  // namespace tofnav::pose
