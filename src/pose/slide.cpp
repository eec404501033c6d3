#include "pose/slide.hpp"

namespace tofnav::pose {
namespace {

/// The best offset (mm) along `u` by the verification's rank; none when it does not beat the
/// pose's by slide_min_gain.
std::optional<double> best_offset(const TrackFrame& frame, const PoseCandidate& c,
                                  const Eigen::Vector3d& u, int steps) {
  const Model& model = frame.model();
  const TrackerParams& p = frame.params();
  const auto [vp, scale] = frame.verify_setup(c.icp.model_to_camera, c.icp.rms_mm);
  double best = c.verification.rank(), best_d = 0;
  for (int k = -steps; k <= steps; ++k) {
    if (k == 0) continue;
    const double d = k * p.noisy.slide.step_mm;
    Eigen::Isometry3d shifted = c.icp.model_to_camera;
    shifted.pretranslate(d * u);
    const double r =
        verify_pose(model, model.verify_points, shifted, frame.cloud(), frame.camera(), vp, scale)
            .rank();
    if (r > best) best = r, best_d = d;
  }
  if (best < c.verification.rank() + p.noisy.slide.min_gain) return std::nullopt;
  return best_d;
}

}  // namespace

std::optional<PoseCandidate> slide(const TrackFrame& frame, const PoseCandidate& c, bool quick) {
  const Model& model = frame.model();
  const TrackerParams& p = frame.params();
  if (!model.symmetric || p.noisy.slide.step_mm <= 0 || c.icp.inliers < p.icp.min_inliers) {
    return std::nullopt;
  }
  // Along the image-plane part of the axis: the depth is ICP's to measure (an end-on view's
  // axis is nearly the line of sight, and a search along it moved the pose in depth by the
  // noise of the evidence).
  const Eigen::Vector3d centre = c.icp.model_to_camera * model.centre;
  const Eigen::Vector3d sight = centre.normalized();
  const Eigen::Vector3d axis = (c.icp.model_to_camera.linear() * model.symmetry_axis).normalized();
  const Eigen::Vector3d across = axis - axis.dot(sight) * sight;
  const double sine = across.norm();
  const int steps = static_cast<int>(p.noisy.slide.range_mm * sine / p.noisy.slide.step_mm);
  if (steps < 1) return std::nullopt;
  const Eigen::Vector3d u = across / sine;
  const std::optional<double> d = best_offset(frame, c, u, steps);
  if (!d) return std::nullopt;
  Eigen::Isometry3d start = c.icp.model_to_camera;
  start.pretranslate(*d * u);
  const IcpResult locked = frame.refine(start, {u, quick, true});
  if (locked.inliers < p.icp.min_inliers) return std::nullopt;
  // The axial position is the anchor's to decide: it must be seen there, not hidden.
  const Verification v = frame.verify(locked);
  const bool anchor_seen =
      v.anchor_facing > 0 && v.anchor_occluded < p.accept.anchor.min_occluded * v.anchor_facing;
  if (!anchor_seen || v.rank() < c.verification.rank() + p.noisy.slide.min_gain)
    return std::nullopt;
  return PoseCandidate{locked, v, true};
}

}  // namespace tofnav::pose
