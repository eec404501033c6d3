#pragma once
// The built-in impactor made wrong the ways user meshes are: wound inward, mixed winding,
// in metres, off-centre, tilted (each the correct mesh transformed, so the truth is known).

#include <random>
#include <utility>

#include <Eigen/Geometry>

#include "geometry/mesh.hpp"
#include "model/cup_frame.hpp"
#include "sim/impactor.hpp"

namespace tofnav::test {

inline geometry::Mesh inward(geometry::Mesh m) {
  for (auto& f : m.faces) std::swap(f[0], f[2]);
  return m;
}

/// About `share` of the faces reversed, chosen at random (seeded).
inline geometry::Mesh mixed(geometry::Mesh m, double share = 0.3, unsigned seed = 5) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution pick(share);
  for (auto& f : m.faces)
    if (pick(rng)) std::swap(f[1], f[2]);
  return m;
}

inline geometry::Mesh scaled(geometry::Mesh m, double factor) {
  for (auto& v : m.vertices) v = (v.cast<double>() * factor).cast<float>();
  return m;
}

/// The cup centre moved to (12, -7, 30) mm.
inline Eigen::Isometry3d off_centre_pose() {
  return Eigen::Isometry3d(Eigen::Translation3d(12, -7, 30));
}

/// Turned 10 deg about an oblique axis and moved.
inline Eigen::Isometry3d tilted_pose() {
  return Eigen::Translation3d(-4, 9, 15) *
         Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d(1, 2, 0.5).normalized());
}

inline geometry::Mesh moved(geometry::Mesh m, const Eigen::Isometry3d& pose) {
  model::transform_mesh(m, pose);
  return m;
}

}  // namespace tofnav::test
