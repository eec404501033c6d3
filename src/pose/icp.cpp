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

/// IcpParams::silhouette_cos: the distance (mm, along the normal n) from the grazing model
/// point p to the measured silhouette, the step from the object (depth within `gate` of p, or
/// nearer) to what lies behind it, searched along the projected normal; none when there is no
/// step within reach or an occluder (far nearer) is met first.
std::optional<double> silhouette_residual(const camera::OrganizedCloud& cloud,
                                          const camera::PinholeCamera& camera,
                                          const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                          double gate, const IcpParams& params) {
  const Eigen::Vector2d u0 = camera.project(p.cast<double>());
  const double mm_per_px = p.z() / camera.fx;
  const Eigen::Vector2d along = camera.project((p + n * float(mm_per_px)).cast<double>()) - u0;
  const double px_per_mm = along.norm() / mm_per_px;
  // A normal along the line of sight moves the projection less than a pixel per pixel's width.
  if (!(along.norm() > 0.3)) return std::nullopt;
  const Eigen::Vector2d dir = along.normalized();
  const int reach = params.silhouette_reach_px;
  enum State { unknown, behind, object, in_front };
  auto state = [&](int step) {
    const Eigen::Vector2d q = u0 + dir * double(step);
    const int qx = static_cast<int>(std::floor(q.x() + 0.5));
    const int qy = static_cast<int>(std::floor(q.y() + 0.5));
    if (qx < 0 || qy < 0 || qx >= cloud.width || qy >= cloud.height) return unknown;
    const Eigen::Vector3f& m = cloud.at(qx, qy);
    if (!camera::OrganizedCloud::valid(m)) return behind;
    if (m.z() < p.z() - 3 * float(gate)) return in_front;
    return m.z() <= p.z() + float(gate) ? object : behind;
  };
  // The step nearest the projection: object at j, behind at j + 1.
  for (int d = 0; d <= reach; ++d) {
    for (const int j : {d, -d - 1}) {
      if (j < -reach || j + 1 > reach) continue;
      const State a = state(j), b = state(j + 1);
      if (a == in_front || b == in_front) return std::nullopt;
      if (a == object && b == behind) return (j + 0.5) / px_per_mm;
    }
  }
  return std::nullopt;
}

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

/// The width in pixels, at depth z, of the part of a symmetric model at point i (twice the
/// point's distance from the axis); infinite for a model without symmetry.
double part_width_px(const Model& model, std::size_t i, float z, double fx) {
  if (!model.symmetric) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d q = model.points[i].cast<double>() - model.centre;
  const Eigen::Vector3d a = model.symmetry_axis.normalized();
  return 2 * (q - q.dot(a) * a).norm() * fx / z;
}

}  // namespace

IcpResult refine_icp(const Model& model, const Eigen::Isometry3d& initial,
                     const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                     const IcpParams& params, const std::vector<std::uint8_t>* foreground,
                     const std::vector<std::uint32_t>* subset) {
  const detail::Projector projector(camera);
  IcpResult result;
  result.model_to_camera = initial;
  double gate = params.initial_gate_mm;
  const int radius = params.search_radius_px;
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
    const Eigen::Matrix3f r = result.model_to_camera.linear().cast<float>();
    const Eigen::Vector3f t = result.model_to_camera.translation().cast<float>();
    const Eigen::Vector3d c = result.model_to_camera * model.centre;
    Matrix6d h = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    double sq = 0;
    int inliers = 0;
    const float gate_sq = float(gate * gate);
    // A residual `res` along `dir` at the model point p, weight w: one row of the normal
    // equations (rotation about the centre c, then translation).
    const auto add_pair = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& dir, double res,
                              double w) {
      Vector6d a;
      a.head<3>() = (p.cast<double>() - c).cross(dir.cast<double>());
      a.tail<3>() = dir.cast<double>();
      h.noalias() += w * a * a.transpose();
      g.noalias() += w * res * a;
    };
    const std::size_t count = subset != nullptr ? subset->size() : model.points.size();
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = subset != nullptr ? (*subset)[k] : k;
      const Eigen::Vector3f p = r * model.points[i] + t;
      const Eigen::Vector3f n = r * model.normals[i];
      if (n.dot(p) >= 0) continue;                       // faces away from the camera
      if (have_visibility && visible[k] == 0) continue;  // hidden by the model itself
      int x, y;
      if (!projector.pixel(p, x, y)) continue;
      if (params.silhouette_cos > 0 && -n.dot(p) < params.silhouette_cos * p.norm() &&
          (model.outer.empty() || model.outer[i] != 0) &&
          part_width_px(model, i, p.z(), camera.fx) >= params.silhouette_min_width_px) {
        if (const std::optional<double> res =
                silhouette_residual(cloud, camera, p, n, gate, params)) {
          // Its own scale: the step is found to a pixel, whatever the depth noise.
          const double u = *res / std::min(gate, params.silhouette_gate_px * p.z() / camera.fx);
          if (std::abs(u) >= 1) continue;
          add_pair(p, n, *res, (1 - u * u) * (1 - u * u));
          continue;
        }
        // No step within reach (the silhouette runs on into something else): paired by depth.
      }
      // Projective association: the measured point at the projection when it is within the
      // gate, else the nearest in a small window (silhouettes, holes). Always taking the
      // nearest of the window would pick, of 9 noisy depths, the one closest to the model:
      // on a noisy sensor the fit then follows the model wherever it is.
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
      if (partner == nullptr) {
        if (params.free_space_reach_px > 0) {
          const Eigen::Vector3f& m = cloud.at(x, y);
          if (!camera::OrganizedCloud::valid(m) || m.z() > p.z() + float(gate)) {  // seen through
            const double band =
                params.free_space_band > 0 ? params.free_space_band * params.min_gate_mm : gate;
            if (const auto pull =
                    free_space_pull(cloud, camera, p, x, y, band, params.free_space_reach_px)) {
              const double scale = (params.free_space_reach_px + 1) * p.z() / camera.fx;
              const double u = pull->first / scale;
              add_pair(p, pull->second, pull->first, (1 - u * u) * (1 - u * u));
            }
          }
        }
        continue;
      }
      const double res = n.cast<double>().dot((*partner - p).cast<double>());
      const double u = res / gate;
      if (std::abs(u) >= 1) continue;
      double w = (1 - u * u) * (1 - u * u);                    // Tukey biweight
      if (params.incidence_weight) w *= -n.dot(p) / p.norm();  // 1 / variance, see IcpParams
      add_pair(p, n, res, w);
      sq += res * res;
      ++inliers;
    }
    result.iterations = iteration + 1;
    result.inliers = inliers;
    result.rms_mm = inliers > 0 ? std::sqrt(sq / inliers) : 0.0;
    if (inliers < params.min_inliers) {
      result.converged = false;
      return result;
    }
    if (evaluate_only) {
      result.iterations = 0;
      result.converged = true;
      return result;
    }
    // Levenberg damping keeps the weakly observed directions still; the spin of a symmetric
    // model about its axis is not observed at all: it is pinned (noise would turn it freely
    // and keep the iteration from converging).
    const double trace = h.trace();
    h.diagonal().array() += params.damping * trace + 1e-9;
    if (model.symmetric) {
      const Eigen::Vector3d axis = result.model_to_camera.linear() * model.symmetry_axis;
      h.topLeftCorner<3, 3>().noalias() += trace * axis * axis.transpose();
    }
    // The lock must hold against a gradient (the spin has none): stiffer.
    if (const double n = params.locked_direction.norm(); n > 0) {
      const Eigen::Vector3d u = params.locked_direction / n;
      h.bottomRightCorner<3, 3>().noalias() += 1e4 * trace * u * u.transpose();
    }
    const Vector6d xi = h.ldlt().solve(g);
    if (!xi.allFinite()) {
      result.converged = false;
      return result;
    }
    const Eigen::Vector3d omega = xi.head<3>();
    const Eigen::Matrix3d rot =
        omega.norm() > 0 ? Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix()
                         : Eigen::Matrix3d::Identity();
    Eigen::Isometry3d next = Eigen::Isometry3d::Identity();
    next.linear() = rot * result.model_to_camera.linear();
    next.translation() = rot * (result.model_to_camera.translation() - c) + c + xi.tail<3>();
    // Re-orthonormalise against drift.
    const Eigen::Quaterniond q(next.linear());
    next.linear() = q.normalized().toRotationMatrix();
    result.model_to_camera = next;
    gate = std::max(params.min_gate_mm, std::min(gate, 3.0 * result.rms_mm));
    const double step = xi.tail<3>().norm() + omega.norm() * lever;
    if (step < params.converged_mm) {
      result.converged = true;
      break;
    }
  }
  return result;
}

}  // namespace tofnav::pose
