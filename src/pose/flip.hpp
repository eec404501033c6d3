#pragma once
// The end-over-end ambiguity of an elongated instrument: at low resolution or with its ends
// hidden, the pose turned 180 deg across its symmetry axis can explain the depth about as well
// (a flipped cup reads as 180 - inclination, -anteversion). check_flip measures how well.

#include <algorithm>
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
  /// Evidence of the pose and of the best alternative: the pixels each explains over the
  /// union of their silhouettes (PixelComparison::evidence) when they share pixels, else (the
  /// alternative lies on other pixels, another object) of their verification points
  /// (flip_evidence).
  double own = 0;
  double flipped = 0;
  IcpResult best;  ///< that alternative (`best.model_to_camera`), refined when asked
  Verification own_verification, best_verification;  ///< of the pose and of `best`
  /// flipped / own (own taken as at least 1 pixel): below 1 the pose explains the measured
  /// pixels better than any alternative.
  double ratio() const { return flipped / std::max(own, 1.0); }
};

/// Refines an alternative pose (e.g. ICP, on other data than the verification's).
using Refine = std::function<IcpResult(const Eigen::Isometry3d&)>;

/// The pose against its alternatives, the pose turned end over end and `alternatives` (e.g. a
/// detection's candidates with the other end). Rivals for the same pixels (silhouettes sharing
/// at least a tenth of the smaller one) are compared by the measured pixels each explains over
/// the union of both silhouettes (compare_explanations: a wrong end leaves the true
/// instrument's pixels unexplained, or its silhouette sees through where the instrument is
/// not; the outline, which a cup seated in the acetabulum fails for either end, is left out
/// with the depth steps). A candidate on other pixels (another object) is compared by the
/// depth evidence of the verification points, supported - 2 violated - misaligned (unlike
/// Verification::rank without the silhouette terms). nullopt when the pose has no such
/// evidence of its own. The turns are 180 deg about two axes across the symmetry axis, through
/// the bounding-box centre and through the model origin (the impactor's cup centre). With
/// `refine` every alternative is refined first. The alternative with the highest ratio
/// counts. `tolerance_scale` as in verify_pose.
std::optional<FlipCheck> check_flip(const Model& model, const Eigen::Isometry3d& model_to_camera,
                                    const camera::OrganizedCloud& cloud,
                                    const camera::PinholeCamera& camera, const VerifyParams& params,
                                    const Refine& refine = {}, double tolerance_scale = 1.0,
                                    std::span<const Eigen::Isometry3d> alternatives = {});

}  // namespace tofnav::pose
