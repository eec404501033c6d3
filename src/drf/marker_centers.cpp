#include "drf/marker_centers.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace tofnav::drf {
namespace {

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

Eigen::Matrix3d ray_covariance(const Eigen::Vector3d& d, double sigma_lateral, double sigma_along) {
  const Eigen::Matrix3d along = d * d.transpose();
  return sigma_lateral * sigma_lateral * (Eigen::Matrix3d::Identity() - along) +
         sigma_along * sigma_along * along;
}

}  // namespace

std::vector<MarkerCenter> locate_markers(const std::vector<Blob>& blobs,
                                         const camera::OrganizedCloud& cloud,
                                         const camera::PinholeCamera& camera, double r,
                                         const CenterParams& params) {
  std::vector<MarkerCenter> out;
  const double f = 0.5 * (camera.fx + camera.fy);
  for (const Blob& blob : blobs) {
    MarkerCenter mc;
    mc.blob = blob;
    const Eigen::Vector3d d = camera.ray(blob.center).normalized();
    const double reach = blob.radius_px + params.ring_px;
    const int x0 = static_cast<int>(std::floor(blob.center.x() - reach));
    const int x1 = static_cast<int>(std::ceil(blob.center.x() + reach));
    const int y0 = static_cast<int>(std::floor(blob.center.y() - reach));
    const int y1 = static_cast<int>(std::ceil(blob.center.y() + reach));
    std::vector<double> rim_t, ring_z;
    for (int y = std::max(0, y0); y <= std::min(cloud.height - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(cloud.width - 1, x1); ++x) {
        if ((Eigen::Vector2d(x, y) - blob.center).norm() > reach) continue;
        const Eigen::Vector3f& pf = cloud.at(x, y);
        if (!camera::OrganizedCloud::valid(pf)) continue;
        const Eigen::Vector3d p = pf.cast<double>();
        const double along = p.dot(d);
        const double rho = (p - along * d).norm();
        ring_z.push_back(p.z());
        if (rho <= r + params.rim_tolerance) {
          rim_t.push_back(along + std::sqrt(std::max(0.0, r * r - rho * rho)));
        }
      }
    if (ring_z.empty()) {
      mc.reason = "no valid depth around the blob";
      out.push_back(mc);
      continue;
    }
    double t = 0.0, sigma_t = 0.0;
    // Rim estimates belong to this sphere only if they are not behind the ring (the plate):
    // keep those within a sphere diameter of the nearest estimate, then a robust mean.
    if (static_cast<int>(rim_t.size()) >= params.min_rim_points) {
      const double tm = median(rim_t);
      std::vector<double> in;
      for (double v : rim_t)
        if (std::abs(v - tm) <= std::max(3.0 * params.depth_sigma, 0.5 * r)) in.push_back(v);
      double mean = 0.0;
      for (double v : in) mean += v;
      mean /= static_cast<double>(in.size());
      t = mean;
      // The rim slope dt/d(depth) grows towards the silhouette: inflate by 2.
      sigma_t = 2.0 * params.depth_sigma / std::sqrt(static_cast<double>(in.size()));
      mc.rim_points = static_cast<int>(in.size());
    }
    if (mc.rim_points < params.min_rim_points) {
      const double z = median(ring_z);
      t = z / d.z() - params.fallback_offset.value_or(0.0);
      sigma_t = params.fallback_sigma;
      mc.rim_points = 0;
    }
    const Eigen::Vector3d c = t * d;
    mc.expected_radius_px = f * r / c.z();
    if (mc.expected_radius_px >= params.min_expected_radius_px) {
      const double ratio = blob.radius_px / mc.expected_radius_px;
      if (ratio < params.min_size_ratio || ratio > params.max_size_ratio) {
        mc.reason = "blob radius " + std::to_string(blob.radius_px) +
                    " px is not a sphere of radius " + std::to_string(r) + " mm at " +
                    std::to_string(c.z()) + " mm (expected " +
                    std::to_string(mc.expected_radius_px) + " px)";
        out.push_back(mc);
        continue;
      }
    }
    mc.marker.position = c;
    mc.marker.covariance = ray_covariance(d, params.lateral_sigma_px * t / f, sigma_t);
    mc.ok = true;
    out.push_back(mc);
  }
  return out;
}

MeasuredMarker fuse_color_ray(const MeasuredMarker& marker, const Eigen::Vector3d& ray_origin,
                              const Eigen::Vector3d& ray_direction, double lateral_sigma) {
  // Minimise (x - c)^T C^-1 (x - c) + |P (x - o)|^2 / s^2, P = I - u u^T the projector across
  // the colour ray: (C^-1 + P / s^2) x = C^-1 c + P o / s^2.
  const Eigen::Vector3d u = ray_direction.normalized();
  const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - u * u.transpose();
  const Eigen::Matrix3d info = marker.covariance.ldlt().solve(Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d a = info + p / (lateral_sigma * lateral_sigma);
  const Eigen::Vector3d b =
      info * marker.position + p * ray_origin / (lateral_sigma * lateral_sigma);
  MeasuredMarker out;
  out.covariance = a.ldlt().solve(Eigen::Matrix3d::Identity());
  out.position = out.covariance * b;
  return out;
}

}  // namespace tofnav::drf
