#pragma once
// Scoring tracked poses against ground truth (DESIGN.md, issue 4): a pose is correct when its
// symmetry axis is within 5 deg and its centre (model origin) within 10 mm of the truth;
// recognition counts only frames where the instrument is visible (visible_fraction >= 0.2);
// false-pose rate = verified poses outside tolerance / all verified poses.

#include <cstddef>

#include <Eigen/Geometry>

#include "core/stats.hpp"
#include "core/track_status.hpp"

namespace tofnav::pose {

struct PoseError {
  double axis_deg = 0;   ///< angle between the symmetry axes
  double centre_mm = 0;  ///< distance between the model origins
};

/// Error of `estimate` against `truth` (both model -> camera), spin about `axis` ignored.
PoseError pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth,
                     const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ());

struct EvaluationParams {
  double max_axis_deg = 5;
  double max_centre_mm = 10;
  double min_visible_fraction = 0.2;
};

struct EvaluationReport {
  int frames = 0;
  int visible_frames = 0;
  int verified = 0;     ///< frames with status tracking
  int correct = 0;      ///< verified and within tolerance on visible frames
  int false_poses = 0;  ///< verified and outside tolerance (any frame with truth)
  double recognition_rate = 0;
  double false_pose_rate = 0;
  ErrorStats axis_error_deg;     ///< over verified poses on visible frames
  ErrorStats position_error_mm;  ///< over verified poses on visible frames
  double ms_median = 0, ms_p95 = 0;
};

class PoseEvaluation {
 public:
  explicit PoseEvaluation(const EvaluationParams& params = {}) : params_(params) {}
  /// One frame: the tracker's status and pose, the truth (when the frame has it) and its
  /// visible fraction, the time spent.
  void add(TrackStatus status, const Eigen::Isometry3d& estimate, const Eigen::Isometry3d* truth,
           double visible_fraction, double ms);
  EvaluationReport report() const;
  /// Error and time values held for the report (bounded by the accumulators' caps).
  std::size_t held() const { return axis_deg_.held() + centre_mm_.held() + ms_.held(); }

 private:
  EvaluationParams params_;
  int frames_ = 0, visible_ = 0, verified_ = 0, correct_ = 0, false_ = 0;
  ErrorAccumulator axis_deg_, centre_mm_, ms_;  ///< exact up to their cap (16384 values)
};

}  // namespace tofnav::pose
