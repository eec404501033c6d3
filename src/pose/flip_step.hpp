#pragma once
// Stage "end-over-end check" (check_flip, TrackerParams::flip_check_every): on every detection
// and now and then while tracking. A detected pose whose turn explains the depth clearly
// better (>= flip.switch_ratio) is replaced by the turn when the turn verifies. Otherwise a
// detected pose whose turn explains it at least flip.max_ratio as well stays `unverified`
// unless detection's rank clearly prefers it. A tracked pose whose turn explains the depth
// better than flip.max_tracked_ratio is dropped.

#include <optional>
#include <span>

#include "pose/track_frame.hpp"

namespace tofnav::pose {

struct FlipOutcome {
  std::optional<double> ratio;            ///< the reported pose's turn ratio, when measured
  std::optional<PoseCandidate> turned;    ///< the turn taken instead of the detected pose
  Rejection rejection = Rejection::none;  ///< flip / no_flip_evidence: the pose is not taken
  bool wrong_end_tracked = false;         ///< tracking followed the wrong end: forget the last pose
};

/// The check of `pose` (`detected`: found from scratch this frame, with the `alternatives`).
FlipOutcome check_end_over_end(const TrackFrame& frame, const PoseCandidate& pose, bool detected,
                               std::span<const Eigen::Isometry3d> alternatives);

}  // namespace tofnav::pose
