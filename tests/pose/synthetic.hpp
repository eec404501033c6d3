#pragma once
// Analytic organised clouds for the pose unit tests: exact ray casts of planes, spheres and
// boxes through a pinhole camera.

#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "geometry/mesh.hpp"

namespace tofnav::pose::test {

inline camera::PinholeCamera test_camera() {
  return camera::PinholeCamera::from_fov(320, 240, 70.0, 55.0);
}

/// A w x h cloud on the rays of a 1-px-per-mm-at-1-m camera centred in the image, pixel (x, y)
/// at depth `depth(x, y)` (called in row-major order).
inline camera::OrganizedCloud on_unit_rays(int w, int h,
                                           const std::function<double(int, int)>& depth) {
  camera::OrganizedCloud c;
  c.width = w;
  c.height = h;
  c.points.resize(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector3f ray((x - w / 2) * 1e-3f, (y - h / 2) * 1e-3f, 1.0f);
      c.points[static_cast<std::size_t>(y) * w + x] = ray * static_cast<float>(depth(x, y));
    }
  }
  return c;
}

/// Casts every pixel's ray (x/z, y/z, 1) through `hit`, which returns the depth z or nullopt.
inline camera::OrganizedCloud cast(
    const camera::PinholeCamera& cam,
    const std::function<std::optional<double>(const Eigen::Vector3d&)>& hit) {
  camera::OrganizedCloud cloud;
  cloud.width = cam.width;
  cloud.height = cam.height;
  cloud.points.assign(static_cast<std::size_t>(cam.width) * cam.height,
                      Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d ray = cam.ray(Eigen::Vector2d(x, y));
      if (auto z = hit(ray)) {
        cloud.points[static_cast<std::size_t>(y) * cam.width + x] = (ray * *z).cast<float>();
      }
    }
  return cloud;
}

/// Plane n . p = d (camera frame): depth along a unit-z ray.
inline std::optional<double> plane_hit(const Eigen::Vector3d& ray, const Eigen::Vector3d& n,
                                       double d) {
  const double den = n.dot(ray);
  if (std::abs(den) < 1e-9) return std::nullopt;
  const double z = d / den;
  return z > 0 ? std::optional<double>(z) : std::nullopt;
}

inline std::optional<double> sphere_hit(const Eigen::Vector3d& ray, const Eigen::Vector3d& c,
                                        double r) {
  const double a = ray.squaredNorm(), b = -2 * ray.dot(c), k = c.squaredNorm() - r * r;
  const double disc = b * b - 4 * a * k;
  if (disc < 0) return std::nullopt;
  return (-b - std::sqrt(disc)) / (2 * a);
}

/// Axis-aligned box (half sizes `h`) posed by `box_to_camera`: slab intersection.
inline std::optional<double> box_hit(const Eigen::Vector3d& ray,
                                     const Eigen::Isometry3d& box_to_camera,
                                     const Eigen::Vector3d& h) {
  const Eigen::Isometry3d inv = box_to_camera.inverse();
  const Eigen::Vector3d o = inv.translation(), d = inv.linear() * ray;
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d(k)) < 1e-12) {
      if (std::abs(o(k)) > h(k)) return std::nullopt;
      continue;
    }
    double a = (-h(k) - o(k)) / d(k), b = (h(k) - o(k)) / d(k);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1 || t0 <= 0) return std::nullopt;
  return t0;  // the ray has unit z, so t is the depth
}

/// A box mesh (outward winding) with half sizes h, centred at the origin.
inline geometry::Mesh box_mesh(const Eigen::Vector3d& h) {
  geometry::Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(float((i & 1) ? h.x() : -h.x()), float((i & 2) ? h.y() : -h.y()),
                            float((i & 4) ? h.z() : -h.z()));
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({q[0], q[1], q[2]});
    m.faces.push_back({q[0], q[2], q[3]});
  }
  return m;
}

}  // namespace tofnav::pose::test
