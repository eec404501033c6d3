#pragma once
// The end-over-end ambiguity of an elongated instrument: at low resolution or with its ends
// hidden, the pose turned 180 deg across its symmetry axis can explain the depth about as well
// (a flipped cup reads as 180 - inclination, -anteversion). check_flip measures how well.

#include <functional>
#include <optional>
#include <span>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "pose/icp.hpp"
#include "pose/model.hpp"
#include "pose/verify.hpp"

namespace tofnav::pose {

/// Depth evidence of a verified pose: supported - 2 violated - misaligned points (see
/// check_flip).
double flip_evidence(const Verification& v);

struct FlipCheck {
  double own = 0;      ///< depth evidence of the pose (see check_flip)
  double flipped = 0;  ///< the best evidence among the alternatives
  IcpResult best;      ///< that alternative (`best.model_to_camera`), refined when asked
  Verification own_verification, best_verification;  ///< of the pose and of `best`
  /// flipped / own: below 1 the pose explains the depth better than any alternative.
  double ratio() const { return flipped / own; }
};

/// Refines an alternative pose (e.g. ICP, on other data than the verification's).
using Refine = std::function<IcpResult(const Eigen::Isometry3d&)>;

/// Depth evidence (supported - 2 violated - misaligned verification points; unlike
/// Verification::rank it leaves out the silhouette terms, which a cup seated in the acetabulum
/// fails for either end) of the pose and of its alternatives: the pose turned end over end and
/// `alternatives` (e.g. a detection's candidates with the other end). nullopt when the pose
/// itself has none. The turns are 180 deg about two axes across the symmetry axis, through the
/// bounding-box centre and through the model origin (the impactor's cup centre). With `refine`
/// every alternative is refined first. The best of them counts. `tolerance_scale` as in
/// verify_pose.
std::optional<FlipCheck> check_flip(const Model& model, const Eigen::Isometry3d& model_to_camera,
                                    const camera::OrganizedCloud& cloud,
                                    const camera::PinholeCamera& camera, const VerifyParams& params,
                                    const Refine& refine = {}, double tolerance_scale = 1.0,
                                    std::span<const Eigen::Isometry3d> alternatives = {});

}  // namespace tofnav::pose
