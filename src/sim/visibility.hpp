#pragma once
// Visible fraction of an object: pixels whose centre ray meets the object first, over pixels
// whose centre ray would meet it with nothing else in the scene (DESIGN.md ground truth).

#include <Eigen/Geometry>

#include "camera/pinhole.hpp"
#include "core/image.hpp"
#include "sim/raycaster.hpp"

namespace tofnav::sim {

struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  ///< inclusive
  bool empty() const { return x1 < x0 || y1 < y0; }
};

/// The pixels an object can cover (its world box projected; the whole image when the box
/// reaches behind the camera).
PixelBox object_pixel_box(const Raycaster& raycaster, const camera::PinholeCamera& camera,
                          const Eigen::Isometry3d& camera_to_world, int object);

struct Visibility {
  int covered = 0;  ///< pixels the object alone would cover
  int visible = 0;  ///< of those, pixels where it is the first surface
  double fraction() const { return covered > 0 ? static_cast<double>(visible) / covered : 0.0; }
};

/// Centre ray of every `step`-th pixel (offset `sub_px` from the pixel centre, the mask's
/// sub-sample); `visible` counts mask == object + 1 when a mask is given (such pixels are
/// covered without casting the object alone), else casts the full scene. The depth camera is
/// undistorted (as every preset's).
Visibility measure_visibility(const Raycaster& raycaster, const camera::PinholeCamera& camera,
                              const Eigen::Isometry3d& camera_to_world, int object,
                              double sub_px = 0.0, int step = 1, const Image8* mask = nullptr);

/// Unit-z ray of an undistorted camera through (u, v).
inline Eigen::Vector3d pixel_ray(const camera::PinholeCamera& c, double u, double v) {
  return {(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0};
}

}  // namespace tofnav::sim
