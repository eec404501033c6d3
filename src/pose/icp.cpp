#include "pose/icp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Cholesky>

#include "pose/projector.hpp"
#include "pose/self_occlusion.hpp"

namespace tofnav::pose {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// IcpParams::free_space_reach_px: the move (mm) across the line of sight, and its
/// direction, that takes the seen-through model point p (at pixel x, y) to the nearest pixel
/// within reach that measures at its depth (within `band`); none without one.
std::optional<std::pair<double, Eigen::Vector3f>> free_space_pull(
    const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
    const Eigen::Vector3f& p, int x, int y, double band, int reach) {
  const Eigen::Vector2d u0 = camera.project(p.cast<double>());
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_dir = Eigen::Vector2d::Zero();
  for (int v = std::max(0, y - reach); v <= std::min(cloud.height - 1, y + reach); ++v) {
    for (int u = std::max(0, x - reach); u <= std::min(cloud.width - 1, x + reach); ++u) {
      const Eigen::Vector3f& m = cloud.at(u, v);
      if (!camera::OrganizedCloud::valid(m) || std::abs(m.z() - p.z()) > float(band)) continue;
      const Eigen::Vector2d d = Eigen::Vector2d(u, v) - u0;
      const double n2 = d.squaredNorm();
      if (n2 < best) best = n2, best_dir = d;
    }
  }
  if (!std::isfinite(best) || best <= 0) return std::nullopt;
  const double px = std::sqrt(best);
  if (px > reach + 0.5) return std::nullopt;
  // To the pixel's near edge: a point over the object's last pixel is where it should be.
  const double move = std::max(0.0, px - 0.5) * p.z() / camera.fx;
  const Eigen::Vector2d dir = best_dir / px;
  return std::make_pair(move, Eigen::Vector3f(float(dir.x()), float(dir.y()), 0.f));
}

/// The normal equations of one Gauss-Newton step (rotation about the centre c, then
/// translation) and the depth residuals' statistics.
struct NormalEquations {
  Matrix6d h = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  double sq = 0;  ///< squared depth residuals of the inliers
  int inliers = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  /// A residual `res` along `dir` at the model point p, weight w: one row.
  void add(const Eigen::Vector3f& p, const Eigen::Vector3f& dir, double res, double w) {
    Vector6d a;
    a.head<3>() = (p.cast<double>() - c).cross(dir.cast<double>());
    a.tail<3>() = dir.cast<double>();
    h.noalias() += w * a * a.transpose();
    g.noalias() += w * res * a;
  }
};

/// Projective association: the measured point at the projection (x, y) of p when it is within
/// the gate, else the nearest in a small window (silhouettes, holes). Always taking the nearest
/// of the window would pick, of 9 noisy depths, the one closest to the model: on a noisy sensor
/// the fit then follows the model wherever it is.
const Eigen::Vector3f* partner_of(const camera::OrganizedCloud& cloud, const Eigen::Vector3f& p,
                                  int x, int y, float gate_sq, int radius,
                                  const std::vector<std::uint8_t>* foreground) {
  float best = gate_sq;
  const Eigen::Vector3f* partner = nullptr;
  if (const std::size_t centre = static_cast<std::size_t>(y) * cloud.width + x;
      (foreground == nullptr || (*foreground)[centre] != 0) &&
      camera::OrganizedCloud::valid(cloud.points[centre]) &&
      (cloud.points[centre] - p).squaredNorm() < gate_sq) {
    partner = &cloud.points[centre];
  }
  const int window = partner == nullptr ? radius : -1;  // -1: no window search
  for (int v = std::max(0, y - window); v <= std::min(cloud.height - 1, y + window); ++v) {
    for (int u = std::max(0, x - window); u <= std::min(cloud.width - 1, x + window); ++u) {
      const std::size_t idx = static_cast<std::size_t>(v) * cloud.width + u;
      if (foreground != nullptr && (*foreground)[idx] == 0) continue;
      const Eigen::Vector3f& s = cloud.points[idx];
      if (!camera::OrganizedCloud::valid(s)) continue;
      const float d = (s - p).squaredNorm();
      if (d < best) best = d, partner = &s;
    }
  }
  return partner;
}

/// IcpParams::free_space_reach_px: the pull of a model point p without a partner whose pixel
/// (x, y) is seen through.
void add_free_space_pair(NormalEquations& eq, const camera::OrganizedCloud& cloud,
                         const camera::PinholeCamera& camera, const Eigen::Vector3f& p, int x,
                         int y, double gate, const IcpParams& params) {
  const Eigen::Vector3f& m = cloud.at(x, y);
  if (camera::OrganizedCloud::valid(m) && m.z() <= p.z() + float(gate)) return;  // not seen through
  const double band =
      params.free_space_band > 0 ? params.free_space_band * params.min_gate_mm : gate;
  if (const auto pull = free_space_pull(cloud, camera, p, x, y, band, params.free_space_reach_px)) {
    const double scale = (params.free_space_reach_px + 1) * p.z() / camera.fx;
    const double u = pull->first / scale;
    eq.add(p, pull->second, pull->first, (1 - u * u) * (1 - u * u));
  }
}

/// What one iteration sees at `pose`: the model points facing the camera and not hidden by the
/// model itself (`visible`, when not empty), paired with the depth (Tukey-weighted, gate).
struct Association {
  const Model& model;
  const camera::OrganizedCloud& cloud;
  const camera::PinholeCamera& camera;
  const detail::Projector& projector;
  const IcpParams& params;
  const std::vector<std::uint8_t>* foreground;
  const std::vector<std::uint32_t>* subset;

  NormalEquations operator()(const Eigen::Isometry3d& pose, double gate,
                             const std::vector<std::uint8_t>* visible) const {
    NormalEquations eq;
    eq.c = pose * model.centre;
    const Eigen::Matrix3f r = pose.linear().cast<float>();
    const Eigen::Vector3f t = pose.translation().cast<float>();
    const float gate_sq = float(gate * gate);
    const std::size_t count = subset != nullptr ? subset->size() : model.points.size();
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = subset != nullptr ? (*subset)[k] : k;
      const Eigen::Vector3f p = r * model.points[i] + t;
      const Eigen::Vector3f n = r * model.normals[i];
      if (n.dot(p) >= 0) continue;                             // faces away from the camera
      if (visible != nullptr && (*visible)[k] == 0) continue;  // hidden by the model itself
      int x, y;
      if (!projector.pixel(p, x, y)) continue;
      const Eigen::Vector3f* partner =
          partner_of(cloud, p, x, y, gate_sq, params.search_radius_px, foreground);
      if (partner == nullptr) {
        if (params.free_space_reach_px > 0) {
          add_free_space_pair(eq, cloud, camera, p, x, y, gate, params);
        }
        continue;
      }
      const double res = n.cast<double>().dot((*partner - p).cast<double>());
      const double u = res / gate;
      if (std::abs(u) >= 1) continue;
      eq.add(p, n, res, (1 - u * u) * (1 - u * u));  // Tukey biweight
      eq.sq += res * res;
      ++eq.inliers;
    }
    return eq;
  }
};

/// The Gauss-Newton step from `pose` (none when it is not finite), and its size (translation
/// + rotation x lever). Levenberg damping keeps the weakly observed directions still; the spin
/// of a symmetric model about its axis is not observed at all: it is pinned (noise would turn
/// it freely and keep the iteration from converging).
std::optional<std::pair<Eigen::Isometry3d, double>> gauss_newton_step(NormalEquations eq,
                                                                      const Eigen::Isometry3d& pose,
                                                                      const Model& model,
                                                                      const IcpParams& params,
                                                                      double lever) {
  Matrix6d& h = eq.h;
  const double trace = h.trace();
  h.diagonal().array() += params.damping * trace + 1e-9;
  if (model.symmetric) {
    const Eigen::Vector3d axis = pose.linear() * model.symmetry_axis;
    h.topLeftCorner<3, 3>().noalias() += trace * axis * axis.transpose();
  }
  // The lock must hold against a gradient (the spin has none): stiffer.
  if (const double n = params.locked_direction.norm(); n > 0) {
    const Eigen::Vector3d u = params.locked_direction / n;
    h.bottomRightCorner<3, 3>().noalias() += 1e4 * trace * u * u.transpose();
  }
  const Vector6d xi = h.ldlt().solve(eq.g);
  if (!xi.allFinite()) return std::nullopt;
  const Eigen::Vector3d omega = xi.head<3>();
  const Eigen::Matrix3d rot =
      omega.norm() > 0 ? Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix()
                       : Eigen::Matrix3d::Identity();
  Eigen::Isometry3d next = Eigen::Isometry3d::Identity();
  next.linear() = rot * pose.linear();
  next.translation() = rot * (pose.translation() - eq.c) + eq.c + xi.tail<3>();
  // Re-orthonormalise against drift.
  const Eigen::Quaterniond q(next.linear());
  next.linear() = q.normalized().toRotationMatrix();
  return std::make_pair(next, xi.tail<3>().norm() + omega.norm() * lever);
}

}  // namespace

IcpResult refine_icp(const Model& model, const Eigen::Isometry3d& initial,
                     const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                     const IcpParams& params, const std::vector<std::uint8_t>* foreground,
                     const std::vector<std::uint32_t>* subset) {
  const detail::Projector projector(camera);
  const Association associate{model, cloud, camera, projector, params, foreground, subset};
  IcpResult result;
  result.model_to_camera = initial;
  double gate = params.initial_gate_mm;
  const double lever = std::max(1.0, 0.5 * model.diameter);
  // Self-occlusion, recomputed when the pose has moved by more than a sampling step.
  SelfOcclusion occlusion;
  std::vector<std::uint8_t> visible;
  Eigen::Isometry3d visibility_pose = initial;
  bool have_visibility = false;
  const bool evaluate_only = params.max_iterations == 0;
  if (evaluate_only) gate = params.min_gate_mm;
  for (int iteration = 0; iteration < std::max(1, params.max_iterations); ++iteration) {
    if (params.self_occlusion) {
      const Eigen::Isometry3d delta = visibility_pose.inverse() * result.model_to_camera;
      const double moved = (delta * model.centre - model.centre).norm() +
                           Eigen::AngleAxisd(delta.linear()).angle() * lever;
      if (!have_visibility || moved > model.sample_step_mm) {
        occlusion.compute(model, result.model_to_camera, camera, subset, visible);
        visibility_pose = result.model_to_camera;
        have_visibility = true;
      }
    }
    const NormalEquations eq =
        associate(result.model_to_camera, gate, have_visibility ? &visible : nullptr);
    result.iterations = iteration + 1;
    result.inliers = eq.inliers;
    result.rms_mm = eq.inliers > 0 ? std::sqrt(eq.sq / eq.inliers) : 0.0;
    if (eq.inliers < params.min_inliers) {
      result.converged = false;
      return result;
    }
    if (evaluate_only) {
      result.iterations = 0;
      result.converged = true;
      return result;
    }
    const auto step = gauss_newton_step(eq, result.model_to_camera, model, params, lever);
    if (!step) {
      result.converged = false;
      return result;
    }
    result.model_to_camera = step->first;
    gate = std::max(params.min_gate_mm, std::min(gate, 3.0 * result.rms_mm));
    if (step->second < params.converged_mm) {
      result.converged = true;
      break;
    }
  }
  return result;
}

}  // namespace tofnav::pose
