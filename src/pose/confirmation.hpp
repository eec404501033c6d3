#pragma once
// Stage "confirm": confirmation over frames on noisy frames (TrackerParams::confirm_frames).
// One frame's verification of a cup a few noisy pixels wide is a small sample, but detection
// from scratch landing on the same pose frame after frame is evidence that adds up: a
// tentative candidate (PoseJudge::tentative) is taken when tentative or verified poses near
// it came out of each of the confirm_frames - 1 frames before.

#include <optional>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "pose/track_frame.hpp"

namespace tofnav::pose {

/// Within confirm_mm / confirm_deg of each other (the evaluation's criterion, about the
/// model's reference point).
bool same_pose(const Model& model, const TrackerParams& params, const Eigen::Isometry3d& a,
               const Eigen::Isometry3d& b);

class Confirmation {
 public:
  /// A pose with the number of consecutive frames that had it.
  struct Chain {
    Eigen::Isometry3d pose;
    int frames = 0;
  };
  /// This frame's tentative candidates, each chained onto the last frame's poses near it.
  std::vector<Chain> chain(const TrackFrame& frame, std::span<const IcpResult> tentative) const;
  /// The longest chain, refined, when it is long enough and still tentative and in place.
  static std::optional<Reported> confirm(const TrackFrame& frame, std::span<const Chain> chains);
  /// Keeps this frame's chains and its verified pose (counting as confirmed) for the next.
  void remember(std::vector<Chain> chains, const std::optional<Eigen::Isometry3d>& verified,
                int confirm_frames);
  void clear() { last_.clear(); }

 private:
  std::vector<Chain> last_;
};

}  // namespace tofnav::pose
