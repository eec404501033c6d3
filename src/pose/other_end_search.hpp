#pragma once
// On a noisy sensor a detection's other end is searched for around it
// (TrackerParams::focused_flip_search): the detection stops at the first candidate that
// verifies, and an end-on view's wrong end often is one, while the true end, 15-25 deg and
// 30 mm away, is beyond ICP's reach from the plain turn.

#include <cstdint>
#include <vector>

#include "pose/track_frame.hpp"

namespace tofnav::pose {

/// The best (up to 3, best first) poses with the other end than `pose` (axis `axis_camera`)
/// that a detection around its silhouette finds; `detections` counts the detections run.
std::vector<Eigen::Isometry3d> search_other_end(const TrackFrame& frame,
                                                const Eigen::Isometry3d& pose,
                                                const Eigen::Vector3d& axis_camera,
                                                std::uint64_t& detections);

}  // namespace tofnav::pose
