#pragma once
// Checks of a markerless instrument pose that need more than the pose module sees: the
// learnt static background. Used by Pipeline (the end-over-end check is pose/flip.hpp).

#include <optional>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "core/image.hpp"
#include "pose/model.hpp"
#include "segment/voxel_background.hpp"

namespace tofnav::pipeline {

/// Pixels within `margin_mm` (at the point's depth) of the instrument's surface points seen
/// through the camera (255): what is not to be learnt as background.
Image8 instrument_pixels(const pose::Model& model, const Eigen::Isometry3d& model_to_camera,
                         const camera::PinholeCamera& camera, double margin_mm);

/// Share of the instrument's camera-facing surface points that the depth supports (within
/// `tolerance_mm`) and that lie on foreground (non-zero in `foreground`); nullopt when none
/// is supported.
std::optional<double> foreground_share(const pose::Model& model,
                                       const Eigen::Isometry3d& model_to_camera,
                                       const camera::OrganizedCloud& cloud,
                                       const camera::PinholeCamera& camera,
                                       const Image8& foreground, double tolerance_mm);

/// The pixels foreground_share() looks at for this pose (its surface points' projections), as a
/// box one pixel larger on each side.
segment::PixelBox foreground_share_box(const pose::Model& model,
                                       const Eigen::Isometry3d& model_to_camera,
                                       const camera::PinholeCamera& camera);

}  // namespace tofnav::pipeline
