#include "pose/flip.hpp"

#include <cmath>
#include <numbers>

#include "pose/render.hpp"

namespace tofnav::pose {
namespace {
/// Share of the smaller silhouette two poses must cover together to be rival accounts of the
/// same pixels.
constexpr double kMinOverlap = 0.1;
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
  ModelDepth own_depth, depth;
  render_model_depth(model, model_to_camera, camera, own_depth);
  bool first = true;
  auto consider = [&](const Eigen::Isometry3d& start) {
    IcpResult alternative;
    alternative.model_to_camera = start;
    if (refine) alternative = refine(start);
    render_model_depth(model, alternative.model_to_camera, camera, depth);
    const PixelComparison c =
        compare_explanations(own_depth, depth, cloud, camera, params, tolerance_scale);
    auto verification = [&] {
      return verify_pose(model, model.verify_points, alternative.model_to_camera, cloud, camera,
                         params, tolerance_scale);
    };
    FlipCheck candidate;
    // Rivals for the same pixels by the pixels; a candidate on other pixels by its points
    // (verified only when needed: the pixels' rival only when it is the best).
    const bool shared = c.overlap >= kMinOverlap * std::min(c.a.silhouette, c.b.silhouette);
    std::optional<Verification> v;
    if (shared) {
      candidate.own = c.a.evidence();
      candidate.flipped = c.b.evidence();
    } else {
      v = verification();
      candidate.own = flip_evidence(out.own_verification);
      candidate.flipped = flip_evidence(*v);
    }
    if (first || candidate.ratio() > out.ratio()) {
      out.own = candidate.own;
      out.flipped = candidate.flipped;
      out.best = alternative;
      out.best_verification = v ? *v : verification();
      first = false;
    }
  };
  // Turned about the bounding-box centre and about the model origin (the cup centre of the
  // impactor), each about two axes across the symmetry axis: x -> c + R (x - c).
  const Eigen::Vector3d axis = model.symmetry_axis.normalized();
  for (const Eigen::Vector3d& pivot : {model.centre, Eigen::Vector3d::Zero().eval()}) {
    Eigen::Vector3d across = axis.unitOrthogonal();
    for (int k = 0; k < 2; ++k) {
      Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
      turn.linear() = Eigen::AngleAxisd(std::numbers::pi, across).toRotationMatrix();
      turn.translation() = pivot - turn.linear() * pivot;
      consider(model_to_camera * turn);
      across = axis.cross(across).normalized();
    }
    if (model.centre.norm() < 1e-9) break;  // both pivots are the same
  }
  for (const Eigen::Isometry3d& alternative : alternatives) consider(alternative);
  return out;
}

}  // namespace tofnav::pose
