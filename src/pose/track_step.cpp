#include "pose/track_step.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tofnav::pose {
namespace {

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

/// ICP moved the pose farther from its prediction than a frame's step (max_track_step_*).
bool jumped(const TrackFrame& frame, const Eigen::Isometry3d& prediction, const IcpResult& icp) {
  const Eigen::Vector3d& centre = frame.model().centre;
  const Eigen::Vector3d moved = icp.model_to_camera * centre - prediction * centre;
  return moved.norm() > frame.params().track.max_step_mm ||
         angle_deg(icp.model_to_camera.linear(), prediction.linear()) >
             frame.params().track.max_step_deg;
}

/// A fit to the depth with its mixed pixels moved that the frame as measured contradicts
/// (raw violation): the fit to the depth unmoved instead, when that verifies and stays.
PoseCandidate unmoved_refit(const TrackFrame& frame, const Eigen::Isometry3d& prediction,
                            const PoseCandidate& c) {
  const IcpResult refit = frame.refine(*frame.fit_unmoved(), prediction);
  if (jumped(frame, prediction, refit)) return c;
  PoseCandidate other = frame.verified(refit);
  return frame.accept(other, PoseOrigin::tracked) ? other : c;
}

}  // namespace

std::optional<Reported> track_from_predictions(const TrackFrame& frame,
                                               std::span<const Eigen::Isometry3d> predictions,
                                               bool report_first) {
  std::optional<Reported> report;
  for (std::size_t k = 0; k < predictions.size(); ++k) {
    PoseCandidate c{frame.refine(predictions[k]), {}, false};
    const bool jump = jumped(frame, predictions[k], c.icp);
    if (!jump) c.verification = frame.verify(c.icp);
    if (!jump && frame.fit_unmoved() != nullptr &&
        frame.judge(c, PoseOrigin::tracked) == Rejection::raw_violation) {
      c = unmoved_refit(frame, predictions[k], c);
    }
    if (!jump && frame.accept(c, PoseOrigin::tracked)) {
      return Reported{c, TrackStatus::tracking, Rejection::none};
    }
    if (report_first && k == 0) {
      report = Reported{c, TrackStatus::unverified,
                        jump ? Rejection::track_step : frame.judge(c, PoseOrigin::tracked)};
    }
  }
  return report;
}

}  // namespace tofnav::pose
