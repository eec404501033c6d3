#pragma once
// Why the tracker did not take a pose: the first test it failed. Text only at the edge
// (PoseResult::rejected, `tofnav track`'s lines), through to_string.

#include <string_view>

namespace tofnav::pose {

enum class Rejection {
  none,
  in_view,           ///< too few camera-facing model points in the image
  inliers,           ///< ICP kept too few pairs
  support,           ///< too little of the facing surface measured where the model has it
  violation,         ///< the camera sees through the model (free space)
  raw_violation,     ///< ... on the frame as measured, at the base tolerance (noisy frames)
  contour,           ///< the silhouette has no background behind it
  contour_points,    ///< too few silhouette points tested
  normal_spread,     ///< the measured normals do not spread as over a cylinder
  depth,             ///< beyond the working volume
  rms,               ///< ICP residual too large
  misaligned,        ///< measured normals disagree with the model's
  score,             ///< verified share too small
  anchor,            ///< the anchor (cup) not seen, or not agreeing
  flip,              ///< the end-over-end check: the turned pose explains the depth as well
  no_flip_evidence,  ///< the end-over-end check found no depth evidence of the pose
  track_step,        ///< ICP moved the pose too far from its prediction
};

/// The reason as `tofnav track` reports it ("" for none, "raw violation", "track step", ...).
std::string_view to_string(Rejection r);

}  // namespace tofnav::pose
