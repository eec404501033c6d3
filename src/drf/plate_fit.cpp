#include "drf/plate_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Eigenvalues>

namespace tofnav::drf {

namespace {

// The cloud's points in the plate region of the tool at its pose (camera frame): inside the
// markers' box grown by the margin, within the first gate of the plate plane, away from the
// spheres and their posts; "" or why there is no region.
std::string plate_candidates(const MarkerGeometry& tool, const Eigen::Isometry3d& tool_to_camera,
                             const camera::OrganizedCloud& cloud,
                             const camera::PinholeCamera& camera, const PlateParams& params,
                             std::vector<Eigen::Vector3d>& candidates) {
  const double plate_z = -*tool.plate_offset;
  Eigen::AlignedBox2d box;
  for (const auto& m : tool.markers) box.extend(m.head<2>());
  box.min().array() -= params.margin_mm;
  box.max().array() += params.margin_mm;
  if (box.isEmpty()) return "empty plate region";
  // Pixel window: the projected corners of the plate region.
  Eigen::AlignedBox2d window;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d corner = box.corner(static_cast<Eigen::AlignedBox2d::CornerType>(k));
    const Eigen::Vector3d c = tool_to_camera * Eigen::Vector3d(corner.x(), corner.y(), plate_z);
    if (!(c.z() > 0)) return "plate behind the camera";
    window.extend(camera.project(c));
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(window.min().x())));
  const int y0 = std::max(0, static_cast<int>(std::floor(window.min().y())));
  const int x1 = std::min(cloud.width - 1, static_cast<int>(std::ceil(window.max().x())));
  const int y1 = std::min(cloud.height - 1, static_cast<int>(std::ceil(window.max().y())));
  const Eigen::Isometry3d to_tool = tool_to_camera.inverse();
  const double keep_out_sq = std::pow(tool.sphere_radius() + params.clearance_mm, 2);
  candidates.reserve(static_cast<std::size_t>(std::max(0, (x1 - x0 + 1) * (y1 - y0 + 1))));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector3f& pf = cloud.at(x, y);
      if (!camera::OrganizedCloud::valid(pf)) continue;
      const Eigen::Vector3d p = pf.cast<double>();
      const Eigen::Vector3d u = to_tool * p;
      if (!box.contains(u.head<2>())) continue;
      if (std::abs(u.z() - plate_z) > params.initial_gate_mm) continue;
      bool near_marker = false;
      for (const auto& m : tool.markers)
        near_marker = near_marker || (u.head<2>() - m.head<2>()).squaredNorm() < keep_out_sq;
      if (!near_marker) candidates.push_back(p);
    }
  return {};
}

}  // namespace

PlateFit fit_plate(const MarkerGeometry& tool, const Eigen::Isometry3d& tool_to_camera,
                   const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                   const PlateParams& params) {
  PlateFit out;
  if (!tool.plate_offset) {
    out.reason = "no plate declared";
    return out;
  }
  const double plate_z = -*tool.plate_offset;
  std::vector<Eigen::Vector3d> candidates;  // camera frame
  out.reason = plate_candidates(tool, tool_to_camera, cloud, camera, params, candidates);
  if (!out.reason.empty()) return out;
  // Plane through the seed, then least squares on the inliers of the current plane: one pass
  // per iteration, the sums taken about the seed's plate centre (no cancellation).
  Eigen::Vector3d normal = tool_to_camera.linear().col(2);
  const Eigen::Vector3d origin = tool_to_camera * Eigen::Vector3d(0, 0, plate_z);
  double offset = normal.dot(origin);
  double gate = params.initial_gate_mm;
  int inliers = 0;
  for (int it = 0; it < params.iterations; ++it) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
    inliers = 0;
    for (const auto& p : candidates) {
      if (std::abs(normal.dot(p) - offset) > gate) continue;
      const Eigen::Vector3d d = p - origin;
      sum += d;
      sum_sq += d * d.transpose();
      ++inliers;
    }
    if (inliers < params.min_points) {
      out.reason = "too few plate points (" + std::to_string(inliers) + ")";
      return out;
    }
    const Eigen::Vector3d mean_d = sum / static_cast<double>(inliers);
    const Eigen::Matrix3d cov = sum_sq / static_cast<double>(inliers) - mean_d * mean_d.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d n = eig.eigenvectors().col(0);
    if (n.dot(tool_to_camera.linear().col(2)) < 0) n = -n;
    normal = n;
    const Eigen::Vector3d mean = origin + mean_d;
    offset = n.dot(mean);
    // The inliers' squared distances from their own plane average to the smallest eigenvalue.
    out.rms_mm = std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
    out.centroid = mean;
    out.scatter = cov;
    gate = std::max(params.min_gate_mm, params.gate_sigmas * out.rms_mm);
  }
  const double deviation =
      std::acos(std::clamp(normal.dot(tool_to_camera.linear().col(2)), -1.0, 1.0)) * 180.0 /
      std::numbers::pi;
  if (deviation > params.max_normal_deviation_deg) {
    out.reason = "plate normal " + std::to_string(deviation) + " deg from the tool's +Z";
    return out;
  }
  out.normal = normal;
  out.points = inliers;
  out.ok = true;
  return out;
}

MeasuredMarker center_above_plate(const PlateFit& plate, double offset, const Eigen::Vector3d& ray,
                                  double lateral_sigma_mm, const PlateParams& params) {
  const Eigen::Vector3d d = ray.normalized();
  const Eigen::Vector3d& n = plate.normal;
  const double cos_n = n.dot(d);  // < 0: the plate faces the camera
  const double t = (n.dot(plate.centroid) + offset) / cos_n;
  MeasuredMarker m;
  m.position = t * d;
  // Plane uncertainty at the centre's foot: offset sigma^2 / N plus the tilt's lever arm
  // (sigma^2 / (N lambda_k) per in-plane direction k of the inlier scatter).
  const double s2 = plate.rms_mm * plate.rms_mm / std::max(plate.points, 1);
  double var_n = s2;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(plate.scatter);
  const Eigen::Vector3d arm = m.position - plate.centroid;
  for (int k = 1; k < 3; ++k) {
    const double lambda = std::max(eig.eigenvalues()[k], 1e-6);
    var_n += s2 * std::pow(arm.dot(eig.eigenvectors().col(k)), 2) / lambda;
  }
  var_n += params.sigma_floor_mm * params.sigma_floor_mm;
  const double sigma_t = std::sqrt(var_n) / std::max(std::abs(cos_n), 0.2);
  const Eigen::Matrix3d along = d * d.transpose();
  m.covariance = lateral_sigma_mm * lateral_sigma_mm * (Eigen::Matrix3d::Identity() - along) +
                 sigma_t * sigma_t * along;
  return m;
}

}  // namespace tofnav::drf
