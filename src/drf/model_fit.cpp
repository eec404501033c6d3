#include "drf/model_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Cholesky>

#include "geometry/rotation.hpp"

namespace tofnav::drf {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct PlatePoint {
  Eigen::Vector3d q;
  double weight;  ///< amplitude weight a_j / a_ref (inverse relative variance)
};

}  // namespace

ModelFit fit_tool_model(const MarkerGeometry& tool, const Eigen::Isometry3d& start,
                        const std::vector<int>& measured_index,
                        const std::vector<Eigen::Vector2d>& blob_centers,
                        const camera::OrganizedCloud& cloud, const Image16& amplitude,
                        const camera::PinholeCamera& camera, const ModelFitParams& params) {
  ModelFit out;
  if (!tool.plate_offset) {
    out.reason = "no plate declared";
    return out;
  }
  if (measured_index.size() != tool.markers.size()) {
    out.reason = "measured_index does not match the tool's markers";
    return out;
  }
  const double h = *tool.plate_offset;
  const double f = 0.5 * (camera.fx + camera.fy);
  const bool weighted = amplitude.width == cloud.width && amplitude.height == cloud.height;
  // The matched spheres' rays.
  std::vector<Eigen::Vector3d> model, rays;
  for (std::size_t i = 0; i < tool.markers.size(); ++i) {
    const int j = measured_index[i];
    if (j < 0 || j >= static_cast<int>(blob_centers.size())) continue;
    model.push_back(tool.markers[i]);
    rays.push_back(camera.ray(blob_centers[static_cast<std::size_t>(j)]).normalized());
  }
  if (model.size() < 3) {
    out.reason = "fewer than 3 matched spheres";
    return out;
  }
  // The plate outline in the tool's XY.
  Eigen::AlignedBox2d outline;
  for (const auto& m : tool.markers) outline.extend(m.head<2>());
  const double margin = tool.plate_margin.value_or(params.default_plate_margin_mm);
  const double keep_out = tool.sphere_radius() + params.clearance_mm;

  Eigen::Matrix3d r = start.linear();
  Eigen::Vector3d p = start.translation();
  double a_ref = 0.0;
  Matrix6d info = Matrix6d::Zero();
  double chi2 = 0.0, sigma0 = 0.0, lateral_sq = 0.0;
  int plate_count = 0;
  for (int it = 0; it < params.iterations; ++it) {
    const Eigen::Isometry3d pose = [&] {
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      t.linear() = r;
      t.translation() = p;
      return t;
    }();
    // Plate pixels: inside the outline shrunk by half a pixel footprint at the plate's depth.
    const double footprint = std::max(p.z(), 1.0) / f;
    Eigen::AlignedBox2d inner = outline;
    const double grow = margin - 0.5 * footprint - params.edge_inset_mm;
    inner.min().array() -= grow;
    inner.max().array() += grow;
    if (inner.isEmpty()) {
      out.reason = "plate too small for the pixel footprint";
      return out;
    }
    Eigen::AlignedBox2d window;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d corner = inner.corner(static_cast<Eigen::AlignedBox2d::CornerType>(k));
      const Eigen::Vector3d c = pose * Eigen::Vector3d(corner.x(), corner.y(), -h);
      if (!(c.z() > 0)) {
        out.reason = "plate behind the camera";
        return out;
      }
      window.extend(camera.project(c));
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(window.min().x())) - 1);
    const int y0 = std::max(0, static_cast<int>(std::floor(window.min().y())) - 1);
    const int x1 = std::min(cloud.width - 1, static_cast<int>(std::ceil(window.max().x())) + 1);
    const int y1 = std::min(cloud.height - 1, static_cast<int>(std::ceil(window.max().y())) + 1);
    const Eigen::Vector3d n = r.col(2);
    std::vector<PlatePoint> plate;
    std::vector<double> amplitudes;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector3f& pf = cloud.at(x, y);
        if (!camera::OrganizedCloud::valid(pf)) continue;
        const Eigen::Vector3d q = pf.cast<double>();
        const Eigen::Vector3d u = r.transpose() * (q - p);
        if (!inner.contains(u.head<2>())) continue;
        if (std::abs(u.z() + h) > params.search_gate_mm) continue;
        bool near_marker = false;
        for (const auto& m : tool.markers)
          near_marker = near_marker || (u.head<2>() - m.head<2>()).norm() < keep_out;
        if (near_marker) continue;
        const double a = weighted ? static_cast<double>(amplitude(x, y)) : 1.0;
        if (!(a > 0.0)) continue;
        plate.push_back({q, a});
        amplitudes.push_back(a);
      }
    if (static_cast<int>(plate.size()) < params.min_plate_points) {
      out.reason = "too few plate points (" + std::to_string(plate.size()) + ")";
      return out;
    }
    if (it == 0) a_ref = median_of(amplitudes);
    // Normalised residuals e_j sqrt(w_j): one robust scale for all.
    std::vector<double> z(plate.size());
    for (std::size_t j = 0; j < plate.size(); ++j) {
      plate[j].weight /= a_ref;
      z[j] = (n.dot(plate[j].q - p) + h) * std::sqrt(plate[j].weight);
    }
    const double med = median_of(z);
    std::vector<double> dev(z.size());
    for (std::size_t j = 0; j < z.size(); ++j) dev[j] = std::abs(z[j] - med);
    sigma0 = std::max(1.4826 * median_of(dev), 0.05);

    Matrix6d hess = Matrix6d::Zero();
    Vector6d grad = Vector6d::Zero();
    chi2 = 0.0;
    lateral_sq = 0.0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      const Eigen::Vector3d rm = r * model[i];
      const Eigen::Vector3d x = rm + p;
      const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - rays[i] * rays[i].transpose();
      const double s = params.lateral_sigma_px * x.norm() / f;
      const Eigen::Vector3d res = proj * x / s;
      Eigen::Matrix<double, 3, 6> j;
      j.leftCols<3>() = proj / s;
      j.rightCols<3>() = -proj * skew(rm) / s;
      hess += j.transpose() * j;
      grad += j.transpose() * res;
      chi2 += res.squaredNorm();
      lateral_sq += std::pow(res.norm() * params.lateral_sigma_px, 2);
    }
    plate_count = 0;
    for (std::size_t k = 0; k < plate.size(); ++k) {
      // Robust weights about the residuals' median: a start a few sigmas off the plate (a
      // prediction carried through an occlusion) still finds its plate in the first step.
      const double t = std::abs(z[k] - med) / sigma0;
      if (t > params.reject_sigmas) continue;
      const double huber = t <= params.huber_sigmas ? 1.0 : params.huber_sigmas / t;
      const double w = huber * plate[k].weight / (sigma0 * sigma0);
      const Eigen::Vector3d arm = plate[k].q - p;
      Vector6d j;
      j.head<3>() = -n;
      j.tail<3>() = n.cross(arm);
      const double e = n.dot(arm) + h;
      hess += w * j * j.transpose();
      grad += w * j * e;
      chi2 += w * e * e;
      ++plate_count;
    }
    if (plate_count < params.min_plate_points) {
      out.reason =
          "too few plate points within the robust gate (" + std::to_string(plate_count) + ")";
      return out;
    }
    info = hess;
    const Vector6d step = hess.ldlt().solve(-grad);
    if (!step.allFinite()) {
      out.reason = "singular normal equations";
      return out;
    }
    p += step.head<3>();
    r = geometry::so3_exp(step.tail<3>()) * r;
    if (step.head<3>().norm() < 1e-4 && step.tail<3>().norm() < 1e-7) break;
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = p;
  const double shift = (p - start.translation()).norm();
  const double turn = geometry::rotation_angle(r, start.linear()) * 180.0 / std::numbers::pi;
  if (shift > params.max_shift_mm || turn > params.max_rotation_deg) {
    out.reason = "model fit moved " + std::to_string(shift) + " mm / " + std::to_string(turn) +
                 " deg from its start";
    return out;
  }
  out.fit.ok = true;
  out.fit.tool_to_camera = pose;
  out.fit.covariance = info.ldlt().solve(Matrix6d::Identity());
  out.fit.chi2 = chi2;
  out.fit.dof = 2 * static_cast<int>(model.size()) + plate_count - 6;
  // FRE: the spheres' distances from their rays (the plate carries the depth).
  out.fit.fre = std::sqrt(lateral_sq / static_cast<double>(model.size())) * p.z() / f;
  out.lateral_rms_px = std::sqrt(lateral_sq / static_cast<double>(model.size()));
  out.plate_points = plate_count;
  out.plate_sigma_mm = sigma0;
  out.ok = out.fit.covariance.allFinite();
  if (!out.ok) out.reason = "singular information";
  return out;
}

}  // namespace tofnav::drf
