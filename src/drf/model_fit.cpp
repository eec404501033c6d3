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

// The median of `v`, reordering it (the caller's scratch).
double median_in_place(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

struct PlatePoint {
  Eigen::Vector3d q;
  double weight;  ///< amplitude weight a_j / a_ref (inverse relative variance)
};

// What one fit needs that does not change between its iterations.
struct FitSetup {
  const MarkerGeometry& tool;
  const camera::OrganizedCloud& cloud;
  const Image16& amplitude;
  const camera::PinholeCamera& camera;
  const ModelFitParams& params;
  double h = 0, f = 0, margin = 0, keep_out_sq = 0;
  bool weighted = false;
  Eigen::AlignedBox2d outline;               ///< the plate outline in the tool's XY
  std::vector<Eigen::Vector3d> model, rays;  ///< the matched spheres and their blobs' rays
};

// The plate pixels at `pose`: inside the outline shrunk by half a pixel footprint at the
// plate's depth, near the plate plane, away from the spheres; "" or why there are none.
std::string select_plate(const FitSetup& s, const Eigen::Matrix3d& r, const Eigen::Vector3d& p,
                         std::vector<PlatePoint>& plate) {
  plate.clear();
  const double footprint = std::max(p.z(), 1.0) / s.f;
  Eigen::AlignedBox2d inner = s.outline;
  const double grow = s.margin - 0.5 * footprint - s.params.edge_inset_mm;
  inner.min().array() -= grow;
  inner.max().array() += grow;
  if (inner.isEmpty()) return "plate too small for the pixel footprint";
  Eigen::AlignedBox2d window;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d corner = inner.corner(static_cast<Eigen::AlignedBox2d::CornerType>(k));
    const Eigen::Vector3d c = r * Eigen::Vector3d(corner.x(), corner.y(), -s.h) + p;
    if (!(c.z() > 0)) return "plate behind the camera";
    window.extend(s.camera.project(c));
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(window.min().x())) - 1);
  const int y0 = std::max(0, static_cast<int>(std::floor(window.min().y())) - 1);
  const int x1 = std::min(s.cloud.width - 1, static_cast<int>(std::ceil(window.max().x())) + 1);
  const int y1 = std::min(s.cloud.height - 1, static_cast<int>(std::ceil(window.max().y())) + 1);
  const Eigen::Matrix3d rt = r.transpose();
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector3f& pf = s.cloud.at(x, y);
      if (!camera::OrganizedCloud::valid(pf)) continue;
      const Eigen::Vector3d q = pf.cast<double>();
      const Eigen::Vector3d u = rt * (q - p);
      if (!inner.contains(u.head<2>())) continue;
      if (std::abs(u.z() + s.h) > s.params.search_gate_mm) continue;
      bool near_marker = false;
      for (const auto& m : s.tool.markers)
        near_marker = near_marker || (u.head<2>() - m.head<2>()).squaredNorm() < s.keep_out_sq;
      if (near_marker) continue;
      const double a = s.weighted ? static_cast<double>(s.amplitude(x, y)) : 1.0;
      if (!(a > 0.0)) continue;
      plate.push_back({q, a});
    }
  if (static_cast<int>(plate.size()) < s.params.min_plate_points) {
    return "too few plate points (" + std::to_string(plate.size()) + ")";
  }
  return {};
}

// The matched spheres' terms of the normal equations: distance of each model centre from its
// blob's ray, in blob-centre sigmas. Adds to `lateral_sq` the squared residuals in px.
void add_spheres(const FitSetup& s, const Eigen::Matrix3d& r, const Eigen::Vector3d& p,
                 Matrix6d& hess, Vector6d& grad, double& chi2, double& lateral_sq) {
  for (std::size_t i = 0; i < s.model.size(); ++i) {
    const Eigen::Vector3d rm = r * s.model[i];
    const Eigen::Vector3d x = rm + p;
    const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - s.rays[i] * s.rays[i].transpose();
    const double sigma = s.params.lateral_sigma_px * x.norm() / s.f;
    const Eigen::Vector3d res = proj * x / sigma;
    Eigen::Matrix<double, 3, 6> j;
    j.leftCols<3>() = proj / sigma;
    j.rightCols<3>() = -proj * skew(rm) / sigma;
    hess += j.transpose() * j;
    grad += j.transpose() * res;
    chi2 += res.squaredNorm();
    lateral_sq += std::pow(res.norm() * s.params.lateral_sigma_px, 2);
  }
}

// The plate pixels' robust terms (Huber about the residuals' median, in the MAD's sigma);
// returns how many got a weight.
int add_plate(const FitSetup& s, const std::vector<PlatePoint>& plate, const std::vector<double>& z,
              double med, double sigma0, const Eigen::Vector3d& n, const Eigen::Vector3d& p,
              Matrix6d& hess, Vector6d& grad, double& chi2) {
  // Upper triangle only (rank-one updates), mirrored at the end.
  Matrix6d upper = Matrix6d::Zero();
  int count = 0;
  for (std::size_t k = 0; k < plate.size(); ++k) {
    // A start a few sigmas off the plate (a prediction carried through an occlusion) still
    // finds its plate in the first step: the weights are about the median.
    const double t = std::abs(z[k] - med) / sigma0;
    if (t > s.params.reject_sigmas) continue;
    const double huber = t <= s.params.huber_sigmas ? 1.0 : s.params.huber_sigmas / t;
    const double w = huber * plate[k].weight / (sigma0 * sigma0);
    const Eigen::Vector3d arm = plate[k].q - p;
    Vector6d j;
    j.head<3>() = -n;
    j.tail<3>() = n.cross(arm);
    const double e = n.dot(arm) + s.h;
    for (int a = 0; a < 6; ++a) {
      const double wa = w * j[a];
      for (int b = a; b < 6; ++b) upper(a, b) += wa * j[b];
    }
    grad += w * e * j;
    chi2 += w * e * e;
    ++count;
  }
  hess += upper.selfadjointView<Eigen::Upper>().toDenseMatrix();
  return count;
}

}  // namespace

namespace {

// One Gauss-Newton step's normal equations at (r, p); "" or why the step cannot be made.
struct StepState {
  Matrix6d hess;
  Vector6d grad;
  double chi2 = 0, lateral_sq = 0, sigma0 = 0, a_ref = 0;
  int plate_count = 0;
};

std::string normal_equations(const FitSetup& s, const Eigen::Matrix3d& r, const Eigen::Vector3d& p,
                             bool first, StepState& st, std::vector<PlatePoint>& plate,
                             std::vector<double>& scratch) {
  if (std::string why = select_plate(s, r, p, plate); !why.empty()) return why;
  if (first) {
    scratch.resize(plate.size());
    for (std::size_t j = 0; j < plate.size(); ++j) scratch[j] = plate[j].weight;
    st.a_ref = median_in_place(scratch);
  }
  // Normalised residuals e_j sqrt(w_j): one robust scale for all.
  const Eigen::Vector3d n = r.col(2);
  std::vector<double> z(plate.size());
  for (std::size_t j = 0; j < plate.size(); ++j) {
    plate[j].weight /= st.a_ref;
    z[j] = (n.dot(plate[j].q - p) + s.h) * std::sqrt(plate[j].weight);
  }
  scratch.assign(z.begin(), z.end());
  const double med = median_in_place(scratch);
  for (std::size_t j = 0; j < z.size(); ++j) scratch[j] = std::abs(z[j] - med);
  st.sigma0 = std::max(1.4826 * median_in_place(scratch), 0.05);

  st.hess.setZero();
  st.grad.setZero();
  st.chi2 = st.lateral_sq = 0.0;
  add_spheres(s, r, p, st.hess, st.grad, st.chi2, st.lateral_sq);
  st.plate_count = add_plate(s, plate, z, med, st.sigma0, n, p, st.hess, st.grad, st.chi2);
  if (st.plate_count < s.params.min_plate_points) {
    return "too few plate points within the robust gate (" + std::to_string(st.plate_count) + ")";
  }
  return {};
}

// The converged pose, refused when it moved too far from the start.
ModelFit finish_fit(const FitSetup& s, const Eigen::Isometry3d& start, const Eigen::Matrix3d& r,
                    const Eigen::Vector3d& p, const StepState& st) {
  ModelFit out;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = r;
  pose.translation() = p;
  const double shift = (p - start.translation()).norm();
  const double turn = geometry::rotation_angle(r, start.linear()) * 180.0 / std::numbers::pi;
  if (shift > s.params.max_shift_mm || turn > s.params.max_rotation_deg) {
    out.reason = "model fit moved " + std::to_string(shift) + " mm / " + std::to_string(turn) +
                 " deg from its start";
    return out;
  }
  const double spheres = static_cast<double>(s.model.size());
  out.fit.ok = true;
  out.fit.tool_to_camera = pose;
  out.fit.covariance = st.hess.ldlt().solve(Matrix6d::Identity());
  out.fit.chi2 = st.chi2;
  out.fit.dof = 2 * static_cast<int>(s.model.size()) + st.plate_count - 6;
  // FRE: the spheres' distances from their rays (the plate carries the depth).
  out.fit.fre = std::sqrt(st.lateral_sq / spheres) * p.z() / s.f;
  out.lateral_rms_px = std::sqrt(st.lateral_sq / spheres);
  out.plate_points = st.plate_count;
  out.plate_sigma_mm = st.sigma0;
  out.ok = out.fit.covariance.allFinite();
  if (!out.ok) out.reason = "singular information";
  return out;
}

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
  FitSetup s{tool, cloud, amplitude, camera, params, 0, 0, 0, 0, false, {}, {}, {}};
  s.h = *tool.plate_offset;
  s.f = 0.5 * (camera.fx + camera.fy);
  s.weighted = amplitude.width == cloud.width && amplitude.height == cloud.height;
  for (std::size_t i = 0; i < tool.markers.size(); ++i) {
    const int j = measured_index[i];
    if (j < 0 || j >= static_cast<int>(blob_centers.size())) continue;
    s.model.push_back(tool.markers[i]);
    s.rays.push_back(camera.ray(blob_centers[static_cast<std::size_t>(j)]).normalized());
  }
  if (s.model.size() < 3) {
    out.reason = "fewer than 3 matched spheres";
    return out;
  }
  for (const auto& m : tool.markers) s.outline.extend(m.head<2>());
  s.margin = tool.plate_margin.value_or(params.default_plate_margin_mm);
  s.keep_out_sq = std::pow(tool.sphere_radius() + params.clearance_mm, 2);

  Eigen::Matrix3d r = start.linear();
  Eigen::Vector3d p = start.translation();
  StepState st;
  std::vector<PlatePoint> plate;
  std::vector<double> scratch;
  for (int it = 0; it < params.iterations; ++it) {
    if (std::string why = normal_equations(s, r, p, it == 0, st, plate, scratch); !why.empty()) {
      out.reason = why;
      return out;
    }
    const Vector6d step = st.hess.ldlt().solve(-st.grad);
    if (!step.allFinite()) {
      out.reason = "singular normal equations";
      return out;
    }
    p += step.head<3>();
    r = geometry::so3_exp(step.tail<3>()) * r;
    if (step.head<3>().norm() < params.converged_mm &&
        step.tail<3>().norm() < params.converged_rad) {
      break;
    }
  }
  return finish_fit(s, start, r, p, st);
}

}  // namespace tofnav::drf
