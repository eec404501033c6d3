#include "pose/flip.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <tbb/parallel_for.h>

#include "pose/render.hpp"

namespace tofnav::pose {
namespace {
/// Share of the smaller silhouette two poses must cover together to be rival accounts of the
/// same pixels.
constexpr double kMinOverlap = 0.1;

/// One start of the check, refined and compared with the pose.
struct Considered {
  IcpResult alternative;
  double own = 0, flipped = 0;
  std::optional<Verification> verification;  ///< when compared by its points
};

/// The turns of `model_to_camera` about the bounding-box centre and about the model origin
/// (the cup centre of the impactor), each about two axes across the symmetry axis
/// (x -> c + R (x - c)), then the alternatives.
std::vector<Eigen::Isometry3d> flip_starts(const Model& model,
                                           const Eigen::Isometry3d& model_to_camera,
                                           std::span<const Eigen::Isometry3d> alternatives) {
  std::vector<Eigen::Isometry3d> starts;
  const Eigen::Vector3d axis = model.symmetry_axis.normalized();
  for (const Eigen::Vector3d& pivot : {model.centre, Eigen::Vector3d::Zero().eval()}) {
    Eigen::Vector3d across = axis.unitOrthogonal();
    for (int k = 0; k < 2; ++k) {
      Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
      turn.linear() = Eigen::AngleAxisd(std::numbers::pi, across).toRotationMatrix();
      turn.translation() = pivot - turn.linear() * pivot;
      starts.push_back(model_to_camera * turn);
      across = axis.cross(across).normalized();
    }
    if (model.centre.norm() < 1e-9) break;  // both pivots are the same
  }
  starts.insert(starts.end(), alternatives.begin(), alternatives.end());
  return starts;
}

}  // namespace

double flip_evidence(const Verification& v) {
  return v.supported - 2.0 * v.violated - v.misaligned;
}

std::optional<FlipCheck> check_flip(const Model& model, const Eigen::Isometry3d& model_to_camera,
                                    const camera::OrganizedCloud& cloud,
                                    const camera::PinholeCamera& camera, const VerifyParams& params,
                                    const Refine& refine, double tolerance_scale,
                                    std::span<const Eigen::Isometry3d> alternatives) {
  FlipCheck out;
  out.own_verification = verify_pose(model, model.verify_points, model_to_camera, cloud, camera,
                                     params, tolerance_scale);
  if (flip_evidence(out.own_verification) <= 0) return std::nullopt;
  ModelDepth own_depth;
  render_model_depth(model, model_to_camera, camera, own_depth);
  const std::vector<Eigen::Isometry3d> starts = flip_starts(model, model_to_camera, alternatives);
  // Each start refined and compared on its own (in parallel), then taken in order.
  std::vector<Considered> considered(starts.size());
  tbb::parallel_for(std::size_t{0}, starts.size(), [&](std::size_t k) {
    Considered& c = considered[k];
    c.alternative.model_to_camera = starts[k];
    if (refine) c.alternative = refine(starts[k]);
    ModelDepth depth;
    render_model_depth(model, c.alternative.model_to_camera, camera, depth);
    const PixelComparison pixels =
        compare_explanations(own_depth, depth, cloud, camera, params, tolerance_scale);
    // Rivals for the same pixels by the pixels; a candidate on other pixels by its points
    // (verified only when needed: the pixels' rival only when it is the best).
    if (pixels.overlap >= kMinOverlap * std::min(pixels.a.silhouette, pixels.b.silhouette)) {
      c.own = pixels.a.evidence();
      c.flipped = pixels.b.evidence();
    } else {
      c.verification = verify_pose(model, model.verify_points, c.alternative.model_to_camera, cloud,
                                   camera, params, tolerance_scale);
      c.own = flip_evidence(out.own_verification);
      c.flipped = flip_evidence(*c.verification);
    }
  });
  for (std::size_t k = 0; k < considered.size(); ++k) {
    const Considered& c = considered[k];
    FlipCheck candidate;
    candidate.own = c.own;
    candidate.flipped = c.flipped;
    if (k == 0 || candidate.ratio() > out.ratio()) {
      out.own = c.own;
      out.flipped = c.flipped;
      out.best = c.alternative;
      out.best_verification =
          c.verification ? *c.verification
                         : verify_pose(model, model.verify_points, c.alternative.model_to_camera,
                                       cloud, camera, params, tolerance_scale);
    }
  }
  return out;
}

}  // namespace tofnav::pose
