#pragma once
// Internal: local measurements of an organised cloud at a pixel (verify_pose,
// compare_explanations): the surface normal, and whether the pixel sits on a depth step.

#include <cmath>

#include <Eigen/Core>

#include "camera/cloud.hpp"

namespace tofnav::pose::detail {

/// The measured normal at (x, y) by central differences `r` pixels apart.
enum class MeasuredNormal { ok, none, step };
inline MeasuredNormal measured_normal(const camera::OrganizedCloud& cloud, int x, int y, int r,
                                      float gap, float bend, Eigen::Vector3f& n) {
  if (x - r < 0 || y - r < 0 || x + r >= cloud.width || y + r >= cloud.height) {
    return MeasuredNormal::none;
  }
  const Eigen::Vector3f& c = cloud.at(x, y);
  const Eigen::Vector3f& a = cloud.at(x + r, y);
  const Eigen::Vector3f& b = cloud.at(x - r, y);
  const Eigen::Vector3f& e = cloud.at(x, y + r);
  const Eigen::Vector3f& f = cloud.at(x, y - r);
  for (const Eigen::Vector3f* p : {&a, &b, &e, &f}) {
    if (!camera::OrganizedCloud::valid(*p) || std::abs(p->z() - c.z()) > gap) {
      return MeasuredNormal::none;
    }
  }
  // A smooth surface passes through the midpoints; across a step (a thin part in front of
  // another surface) the centre lies on one side (bend > 0 to test it).
  if (bend > 0 && (std::abs(c.z() - 0.5f * (a.z() + b.z())) > bend ||
                   std::abs(c.z() - 0.5f * (e.z() + f.z())) > bend)) {
    return MeasuredNormal::step;
  }
  n = (a - b).cross(e - f);
  const float len = n.norm();
  if (!(len > 0)) return MeasuredNormal::none;
  n /= len;
  return MeasuredNormal::ok;
}

/// A measurement at (x, y) of depth `z` on a depth discontinuity: a 4-neighbour in the image
/// is invalid or further than `gap` in depth (a mixed pixel, part object, part background).
inline bool on_depth_step(const camera::OrganizedCloud& cloud, int x, int y, float z, float gap) {
  constexpr int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int u = x + dx[k], v = y + dy[k];
    if (u < 0 || v < 0 || u >= cloud.width || v >= cloud.height) continue;
    const Eigen::Vector3f& q = cloud.at(u, v);
    if (!camera::OrganizedCloud::valid(q) || std::abs(q.z() - z) > gap) return true;
  }
  return false;
}

}  // namespace tofnav::pose::detail
