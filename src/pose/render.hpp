#pragma once
// The model's depth as the camera would measure it at a pose (its surface samples splatted
// into a z-buffer), and the comparison of two poses by the measured pixels each explains.
// Verification counts model points; a wrong pose's account of the image is silent about the
// measured surface it leaves unexplained (the true instrument in front of it is "occluded",
// beside it is not looked at). Over the union of two poses' silhouettes every measured pixel
// counts once, for the pose that explains it.

#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "pose/model.hpp"
#include "pose/verify.hpp"

namespace tofnav::pose {

/// A z-buffer over the bounding box of the model's projection.
struct ModelDepth {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  std::vector<float> z;                 ///< camera-frame depth, mm; +inf where the model is not
  std::vector<Eigen::Vector3f> normal;  ///< camera-frame unit normal of the nearest sample
  /// +inf outside the box.
  float at(int x, int y) const {
    if (x < x0 || y < y0 || x >= x0 + width || y >= y0 + height) return kEmpty;
    return z[static_cast<std::size_t>(y - y0) * width + (x - x0)];
  }
  static constexpr float kEmpty = std::numeric_limits<float>::infinity();
};

/// Splats the camera-facing Model::points at `model_to_camera` into `out`: each a disc on its
/// tangent plane, 0.8 sampling steps in radius (at least half a pixel's diagonal), covering the
/// pixels whose ray meets it; the nearest surface kept.
void render_model_depth(const Model& model, const Eigen::Isometry3d& model_to_camera,
                        const camera::PinholeCamera& camera, ModelDepth& out);

/// How one pose accounts for the measured pixels of a region.
struct ExplainedPixels {
  int silhouette = 0;  ///< pixels of the region the pose's model covers
  int explained = 0;   ///< measured depth within tolerance of the model's
  int violated = 0;    ///< measured depth behind the model's (seen through it)
  int occluded = 0;    ///< measured depth in front of the model's
  int missing = 0;     ///< no measurement at a covered pixel
  int misaligned = 0;  ///< depth within tolerance, the measured normal disagrees
  /// explained - 2 violated - misaligned: the measured pixels the pose accounts for, less
  /// those it contradicts.
  double evidence() const { return explained - 2.0 * violated - misaligned; }
};

struct PixelComparison {
  ExplainedPixels a, b;
  int region = 0;   ///< pixels of the union of both silhouettes (less the depth steps)
  int overlap = 0;  ///< ... covered by both
};

/// Both poses over the union of their silhouettes: a pixel counts for a pose when the model
/// covers it there and the measured depth agrees within the verification tolerance (params'
/// tolerance_mm + tolerance_rel x z, times `tolerance_scale`) and the measured normal (over
/// `normal_baseline_mm`, where measurable) is within acos(min_normal_agreement) of the
/// model's. A pixel on a depth discontinuity (a 4-neighbour further than twice the tolerance,
/// or invalid) is left out: at low resolution the mixed pixels of a silhouette are a large
/// share of it.
PixelComparison compare_explanations(const ModelDepth& a, const ModelDepth& b,
                                     const camera::OrganizedCloud& cloud,
                                     const camera::PinholeCamera& camera,
                                     const VerifyParams& params, double tolerance_scale = 1.0);

}  // namespace tofnav::pose
