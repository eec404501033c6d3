#pragma once
// Stage "detect when needed": detection from scratch (detector.hpp) in rounds with new random
// seeds, restricted to the foreground when there is one, then without it. Each kept pose gets
// a full ICP, the slide search on noisy frames, and the verification.

#include <cstdint>
#include <optional>
#include <vector>

#include "pose/track_frame.hpp"
#include "pose/tracker.hpp"

namespace tofnav::pose {

struct DetectOutcome {
  /// The first verified detection (`tracking`), else the first one found (`unverified`).
  std::optional<Reported> report;
  /// The last detection's candidates with the other end: the end-over-end check's
  /// alternatives.
  std::vector<Eigen::Isometry3d> opposite;
  /// Candidates short of verification for the confirmation over frames (PoseJudge::tentative;
  /// only with `confirming`).
  std::vector<IcpResult> tentative;
};

/// `pose`'s symmetry axis points against `axis` (the model's other end).
bool other_end(const Model& model, const Eigen::Isometry3d& pose, const Eigen::Vector3d& axis);

/// The detector's parameters for a detection with seed offset `seed` (working volume, seed).
DetectorParams detector_params(const TrackerParams& params, std::uint64_t seed);

/// `detections` counts the detections run (each gets a new seed); `give_up`: the rounds may
/// give up on evidence (DetectorParams::give_up_iterations); `recent`: a verified pose was
/// seen lately (TrackerParams::recent_detection_rounds).
DetectOutcome detect_pose(const TrackFrame& frame, const FrameHints& hints,
                          std::uint64_t& detections, bool confirming, bool give_up, bool recent);

}  // namespace tofnav::pose
