#include "nav/pivot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/SVD>

#include "geometry/rotation.hpp"

namespace tofnav::nav {

namespace {

/// Variance (trace) of the point `x` (camera frame) moved by a left perturbation of `pose`.
double point_variance(const Eigen::Vector3d& lever, const Eigen::Matrix<double, 6, 6>& cov) {
  Eigen::Matrix<double, 3, 6> j;
  j << Eigen::Matrix3d::Identity(), -geometry::skew(lever);
  return (j * cov * j.transpose()).trace();
}

}  // namespace

double tip_variance(const Eigen::Isometry3d& pointer_to_camera,
                    const Eigen::Matrix<double, 6, 6>& pointer_covariance,
                    const Eigen::Isometry3d& reference_to_camera,
                    const Eigen::Matrix<double, 6, 6>& reference_covariance,
                    const Eigen::Vector3d& tip_in_marker) {
  const Eigen::Vector3d tip = pointer_to_camera * tip_in_marker;
  // Independent errors of the two poses; rotating into the reference keeps the trace.
  return point_variance(pointer_to_camera.linear() * tip_in_marker, pointer_covariance) +
         point_variance(tip - reference_to_camera.translation(), reference_covariance);
}

double expected_pivot_rms(std::span<const double> tip_variances) {
  const double n = static_cast<double>(tip_variances.size());
  if (n < 3) return 0.0;
  double sum = 0.0;
  for (double v : tip_variances) sum += v;
  return std::sqrt((3.0 * n - 6.0) / (3.0 * n) * sum / n);
}

bool residual_explained_by_noise(const PivotCalibration& c) {
  if (!c.ok || c.expected_rms <= 0.0 || c.samples < 3) return false;
  // chi2_{0.99}(k) / k by Wilson-Hilferty: (1 - 2/(9k) + z sqrt(2/(9k)))^3, z = 2.326.
  const double k = 3.0 * c.samples - 6.0;
  const double a = 2.0 / (9.0 * k);
  const double bound = std::pow(1.0 - a + 2.326 * std::sqrt(a), 3);
  return c.rms * c.rms <= bound * c.expected_rms * c.expected_rms;
}

std::string pivot_rejection(const PivotCalibration& c, double max_rms) {
  if (!c.ok) return c.problem;
  if (c.rms <= max_rms || residual_explained_by_noise(c)) return "";
  char buf[200];
  if (c.expected_rms > 0.0) {
    std::snprintf(buf, sizeof buf,
                  "pivot calibration residual %.2f mm exceeds %.2f mm and what the tracking "
                  "noise explains (%.2f mm expected): calibrate again",
                  c.rms, max_rms, c.expected_rms);
  } else {
    std::snprintf(buf, sizeof buf,
                  "pivot calibration residual %.2f mm exceeds %.2f mm: calibrate again", c.rms,
                  max_rms);
  }
  return buf;
}

PivotCalibration calibrate_pivot(std::span<const Eigen::Isometry3d> pointer_to_reference,
                                 const PivotParams& params) {
  PivotCalibration out;
  const int n = static_cast<int>(pointer_to_reference.size());
  out.samples = n;
  if (n < std::max(params.min_samples, 3)) {
    out.problem = "pivot calibration: " + std::to_string(n) + " poses, need at least " +
                  std::to_string(std::max(params.min_samples, 3));
    return out;
  }
  Eigen::MatrixXd a(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d& pose = pointer_to_reference[static_cast<std::size_t>(i)];
    if (!pose.matrix().allFinite()) {
      out.problem = "pivot calibration: pose " + std::to_string(i) + " is not finite";
      return out;
    }
    a.block<3, 3>(3 * i, 0) = pose.linear();
    a.block<3, 3>(3 * i, 3) = -Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = -pose.translation();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (sv(5) < params.min_conditioning * sv(0)) {
    out.problem =
        "pivot calibration: the motion turned about one axis only; pivot in two directions";
    return out;
  }
  const Eigen::VectorXd x = svd.solve(b);
  out.tip_in_marker = x.head<3>();
  out.pivot_in_reference = x.tail<3>();
  // The cone the shaft (marker origin -> tip) swept; spinning about the shaft does not count.
  const Eigen::Vector3d first = pointer_to_reference.front().linear() * out.tip_in_marker;
  for (const Eigen::Isometry3d& pose : pointer_to_reference) {
    out.rotation_range = std::max(
        out.rotation_range, geometry::angle_between(first, pose.linear() * out.tip_in_marker));
  }
  if (out.rotation_range < params.min_rotation_range) {
    out.problem = "pivot calibration: the pointer tilted only " +
                  std::to_string(static_cast<int>(std::round(degrees(out.rotation_range)))) +
                  " deg (need " +
                  std::to_string(static_cast<int>(std::round(degrees(params.min_rotation_range)))) +
                  "): pivot it further about the tip";
    return out;
  }
  double sum = 0.0;
  for (const Eigen::Isometry3d& pose : pointer_to_reference) {
    const double r = (pose * out.tip_in_marker - out.pivot_in_reference).norm();
    sum += r * r;
    out.max_residual = std::max(out.max_residual, r);
  }
  out.rms = std::sqrt(sum / n);
  if (3 * n > 6) {
    const Eigen::VectorXd inv_sv2 = sv.array().square().inverse();
    const Eigen::MatrixXd v = svd.matrixV();
    const Eigen::MatrixXd n_inv = v * inv_sv2.asDiagonal() * v.transpose();
    const double per_coordinate = sum / (3.0 * n - 6.0);
    out.tip_sigma = std::sqrt(per_coordinate * n_inv.topLeftCorner<3, 3>().trace());
  }
  out.ok = true;
  return out;
}

}  // namespace tofnav::nav
