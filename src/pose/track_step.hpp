#pragma once
// Stage "track from the prediction": ICP from each predicted pose, the first that verifies
// (and did not jump from its prediction) wins.

#include <optional>
#include <span>

#include "pose/track_frame.hpp"

namespace tofnav::pose {

/// The tracked pose (`tracking`), or with `report_first` the first prediction's refinement
/// (`unverified`, with its rejection) when none verifies; none otherwise.
std::optional<Reported> track_from_predictions(const TrackFrame& frame,
                                               std::span<const Eigen::Isometry3d> predictions,
                                               bool report_first);

}  // namespace tofnav::pose
