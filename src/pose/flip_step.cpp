#include "pose/flip_step.hpp"

#include "pose/detector.hpp"
#include "pose/flip.hpp"

namespace tofnav::pose {
namespace {

/// A detected pose whose turn explains the depth nearly as well: the depth alone cannot tell
/// the ends apart; the silhouette may (a free-standing instrument's outline against its
/// background): detection's rank decides when it clearly prefers the pose. A pose the slide
/// search placed must at least explain the depth as well as its turn does: it was moved to
/// where the evidence is best, its turn was not (at 700 mm a pose turned end over end, its cup
/// on the handle, turn ratio 1.14, won the ranks and was held five frames).
bool ambiguous(const TrackFrame& frame, const FlipCheck& flip, bool slid) {
  const double own_rank = detection_rank(frame.model(), flip.own_verification);
  const double other_rank = detection_rank(frame.model(), flip.best_verification);
  return (slid && flip.ratio() >= 1.0) ||
         !(own_rank > 0 && other_rank < frame.params().flip.max_ratio * own_rank);
}

}  // namespace

FlipOutcome check_end_over_end(const TrackFrame& frame, const PoseCandidate& pose, bool detected,
                               std::span<const Eigen::Isometry3d> alternatives) {
  const TrackerParams& p = frame.params();
  const Eigen::Isometry3d& model_to_camera = pose.icp.model_to_camera;
  const auto [vp, scale] = frame.verify_setup(model_to_camera, pose.icp.rms_mm);
  // Without the free-space pairs: they fit the turned pose to the lab's stand (a 24 mm rod
  // under the clamp) as well as the true one (700 mm: 96-97 % recognised instead of 99-100).
  const Refine refine = [&frame](const Eigen::Isometry3d& from) {
    return frame.refine(from, {Eigen::Vector3d::Zero(), false, false});
  };
  const std::optional<FlipCheck> flip = check_flip(frame.model(), model_to_camera, frame.cloud(),
                                                   frame.camera(), vp, refine, scale, alternatives);
  FlipOutcome out;
  if (!flip) {
    out.rejection = Rejection::no_flip_evidence;
    return out;
  }
  out.ratio = flip->ratio();
  if (!detected) {
    if (flip->ratio() >= p.flip.max_tracked_ratio) {
      out.rejection = Rejection::flip;
      out.wrong_end_tracked = true;
    }
    return out;
  }
  if (flip->ratio() >= p.flip.switch_ratio) {
    // The other end explains the depth clearly better: the detection took the wrong end.
    const PoseCandidate turned = frame.verified(flip->best);
    if (frame.accept(turned, PoseOrigin::detected)) {
      out.turned = turned;
      out.ratio = 1.0 / flip->ratio();
      return out;
    }
    // A rival that does not verify is no better account than one in the band below: the
    // ranks decide (a cup seen end on close up: rivals explain more pixels, rank far lower).
    // Not on a noisy frame: there the ranks took poses 10 deg and 130 deg wrong.
    if (frame.noisy() && p.noisy.refuse_unverified_turn) {
      out.rejection = Rejection::flip;
      return out;
    }
  }
  if (flip->ratio() >= p.flip.max_ratio && ambiguous(frame, *flip, pose.slid)) {
    out.rejection = Rejection::flip;
  }
  return out;
}

}  // namespace tofnav::pose
