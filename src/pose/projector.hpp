#pragma once
// Internal: fast projection into the depth image (the pinhole model without the Newton
// inverse; distortion applied when the camera has it).

#include <cmath>

#include <Eigen/Core>

#include "camera/pinhole.hpp"

namespace tofnav::pose::detail {

class Projector {
 public:
  explicit Projector(const camera::PinholeCamera& camera)
      : camera_(camera), plain_(camera.distortion.is_zero()) {}
  /// Pixel (rounded) of a camera-frame point; false when behind the camera or outside.
  bool pixel(const Eigen::Vector3f& p, int& x, int& y) const {
    if (!(p.z() > 1e-3f)) return false;
    double u, v;
    if (plain_) {
      u = camera_.fx * p.x() / p.z() + camera_.cx;
      v = camera_.fy * p.y() / p.z() + camera_.cy;
    } else {
      const Eigen::Vector2d q = camera_.project(p.cast<double>());
      u = q.x(), v = q.y();
    }
    // Rounding by floor(u + 0.5) (llround is a library call; this is the hot loop).
    if (!(u > -0.5 && v > -0.5 && u < camera_.width - 0.5 && v < camera_.height - 0.5)) {
      return false;
    }
    x = static_cast<int>(u + 0.5);
    y = static_cast<int>(v + 0.5);
    return x < camera_.width && y < camera_.height;
  }

 private:
  const camera::PinholeCamera& camera_;
  bool plain_;
};

}  // namespace tofnav::pose::detail
