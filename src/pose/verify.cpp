#include "pose/verify.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "pose/measured_normal.hpp"
#include "pose/projector.hpp"
#include "pose/self_occlusion.hpp"

namespace tofnav::pose {

using detail::measured_normal;
using detail::MeasuredNormal;

namespace {

/// A measurement behind the model point p (pixel x, y) within reach of a surface at its depth:
/// free space only when no measurement within one pixel (or, on a noisy sensor, within half
/// the tolerance sideways) reaches the point (a point rounded across a silhouette is not a
/// violation); with `discontinuity_neutral` a mixed pixel on a depth step (part object, part
/// background: ToF reports a depth in between) says nothing about free space either.
bool near_surface(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera, int x,
                  int y, const Eigen::Vector3f& p, float measured_z, float tol,
                  bool discontinuity_neutral) {
  const int reach = std::max(1, static_cast<int>(std::lround(0.5 * tol * camera.fx / p.z())));
  for (int yy = std::max(0, y - reach); yy <= std::min(cloud.height - 1, y + reach); ++yy)
    for (int xx = std::max(0, x - reach); xx <= std::min(cloud.width - 1, x + reach); ++xx) {
      const Eigen::Vector3f& q = cloud.at(xx, yy);
      if (camera::OrganizedCloud::valid(q) && q.z() - p.z() <= tol) return true;
    }
  return discontinuity_neutral && detail::on_depth_step(cloud, x, y, measured_z, 2 * tol);
}

/// The measured normal at (x, y) over a baseline of about params.normal_baseline_mm.
MeasuredNormal measured_normal_at(const camera::OrganizedCloud& cloud,
                                  const camera::PinholeCamera& camera, int x, int y,
                                  const Eigen::Vector3f& p, float tol, const VerifyParams& params,
                                  Eigen::Vector3f& measured) {
  if (!(params.min_normal_agreement > -1)) return MeasuredNormal::none;
  const int step_px = std::max(
      1, static_cast<int>(std::lround(0.5 * params.normal_baseline_mm * camera.fx / p.z())));
  return measured_normal(cloud, x, y, step_px, 4.0f * tol + float(2 * step_px * p.z() / camera.fx),
                         params.discontinuity_neutral ? tol : 0.0f, measured);
}

/// A supported silhouette point p (grazing, on the model's outer surface): a step outwards
/// along its normal by a few pixels' footprint must find background (or no depth).
void test_contour(Verification& v, const detail::Projector& projector,
                  const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                  const Eigen::Vector3f& p, const Eigen::Vector3f& normal, float tol,
                  const VerifyParams& params) {
  const Eigen::Vector3f out = p + normal * float(params.contour_offset_px * p.z() / camera.fx);
  int qx, qy;
  if (!projector.pixel(out, qx, qy)) return;
  ++v.contour;
  const Eigen::Vector3f& q = cloud.at(qx, qy);
  if (!camera::OrganizedCloud::valid(q) || q.z() > p.z() + params.contour_margin * tol) {
    ++v.contour_supported;
  }
}

/// The shares and scores of the counts; `normal_sum` / `normal_moments` of the supported
/// points' normals.
void summarise(Verification& v, const Eigen::Vector3f& normal_sum,
               const Eigen::Matrix3f& normal_moments) {
  const double denominator = v.supported + v.violated + v.misaligned + 0.1 * v.missing;
  v.score = denominator > 0 ? v.supported / denominator : 0.0;
  const double anchor_denominator =
      v.anchor_supported + v.anchor_violated + v.anchor_misaligned + 0.1 * v.anchor_missing;
  v.anchor_score = anchor_denominator > 0 ? v.anchor_supported / anchor_denominator : 0.0;
  v.violation_share = v.facing > 0 ? double(v.violated) / v.facing : 0.0;
  v.support_share = v.facing > 0 ? double(v.supported) / v.facing : 0.0;
  v.normal_spread = v.supported > 0 ? 1.0 - normal_sum.norm() / v.supported : 0.0;
  v.contour_share = v.contour > 0 ? double(v.contour_supported) / v.contour : 0.0;
  if (v.supported > 0) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(normal_moments,
                                                             Eigen::EigenvaluesOnly);
    v.constraint = std::max(0.0f, eig.eigenvalues()(0)) / v.supported;
  }
  v.misaligned_share =
      v.supported + v.misaligned > 0 ? double(v.misaligned) / (v.supported + v.misaligned) : 0.0;
}

}  // namespace

Verification verify_pose(const Model& model, const std::vector<std::uint32_t>& indices,
                         const Eigen::Isometry3d& model_to_camera,
                         const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                         const VerifyParams& params, double tolerance_scale) {
  const detail::Projector projector(camera);
  const Eigen::Matrix3f r = model_to_camera.linear().cast<float>();
  const Eigen::Vector3f t = model_to_camera.translation().cast<float>();
  Verification v;
  const float near_gap = float(0.1 * model.diameter);
  Eigen::Vector3f normal_sum = Eigen::Vector3f::Zero();
  Eigen::Matrix3f normal_moments = Eigen::Matrix3f::Zero();
  const std::size_t n = indices.empty() ? model.points.size() : indices.size();
  std::vector<std::uint8_t> visible;
  if (params.self_occlusion) {
    SelfOcclusion occlusion;
    occlusion.compute(model, model_to_camera, camera, indices.empty() ? nullptr : &indices,
                      visible);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = indices.empty() ? static_cast<std::uint32_t>(k) : indices[k];
    const Eigen::Vector3f p = r * model.points[i] + t;
    const Eigen::Vector3f normal = r * model.normals[i];
    const float range = p.norm();
    if (normal.dot(p) > params.max_normal_cos * range) continue;  // faces away
    int x, y;
    if (!projector.pixel(p, x, y)) continue;
    const bool anchor = !model.anchor.empty() && model.anchor[i] != 0;
    ++v.in_view;
    v.anchor_in_view += anchor;
    if (!visible.empty() && visible[k] == 0) continue;  // hidden by the model itself
    ++v.facing;
    v.anchor_facing += anchor;
    const Eigen::Vector3f& m = cloud.at(x, y);
    if (!camera::OrganizedCloud::valid(m)) {
      ++v.missing;
      v.anchor_missing += anchor;
      continue;
    }
    const float tol = float(tolerance_scale * (params.tolerance_mm + params.tolerance_rel * p.z()));
    const float dz = m.z() - p.z();
    const float incidence = std::abs(normal.dot(p)) / range;  // |cos|, 0 = grazing
    if (dz > tol) {
      if (incidence < params.grazing_cos ||
          near_surface(cloud, camera, x, y, p, m.z(), tol, params.discontinuity_neutral)) {
        ++v.occluded;  // neutral
        v.anchor_occluded += anchor;
      } else {
        ++v.violated;
        v.anchor_violated += anchor;
      }
    } else if (dz < -tol) {
      ++v.occluded;
      v.anchor_occluded += anchor;
      v.anchor_occluded_near += anchor && dz > -near_gap;
    } else {
      Eigen::Vector3f measured;
      const MeasuredNormal state =
          measured_normal_at(cloud, camera, x, y, p, tol, params, measured);
      // Without a measurable normal (none, or straddling a step) the depth agreement decides.
      if (state == MeasuredNormal::ok &&
          std::abs(measured.dot(normal)) < params.min_normal_agreement) {
        ++v.misaligned;
        v.anchor_misaligned += anchor;
      } else {
        ++v.supported;
        v.anchor_supported += anchor;
        normal_sum += normal;
        normal_moments.noalias() += normal * normal.transpose();
        if (incidence < params.contour_cos && (model.outer.empty() || model.outer[i] != 0)) {
          test_contour(v, projector, cloud, camera, p, normal, tol, params);
        }
      }
    }
  }
  summarise(v, normal_sum, normal_moments);
  return v;
}

}  // namespace tofnav::pose
