#pragma once
// Organised point clouds from depth images, and their colours from the rig's colour camera.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "camera/pinhole.hpp"
#include "core/image.hpp"

namespace tofnav::camera {

/// One point per depth pixel, row-major, camera frame, mm; NaN where there is no depth.
struct OrganizedCloud {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> points;

  const Eigen::Vector3f& at(int x, int y) const {
    return points[static_cast<std::size_t>(y) * width + x];
  }
  static bool valid(const Eigen::Vector3f& p) { return p.z() == p.z(); }  // not NaN
  std::size_t valid_count() const;
};

/// The undistorted unit-z ray of every pixel of a camera, computed once and reused per frame.
class RayTable {
 public:
  RayTable() = default;
  explicit RayTable(const PinholeCamera& camera);
  const PinholeCamera& camera() const { return camera_; }
  /// (x/z, y/z) of pixel (x, y)
  const Eigen::Vector2f& at(int x, int y) const {
    return rays_[static_cast<std::size_t>(y) * camera_.width + x];
  }

 private:
  PinholeCamera camera_;
  std::vector<Eigen::Vector2f> rays_;
};

/// Back-projects a raw depth image (value x unit_mm = z in mm, 0 = none).
OrganizedCloud backproject(const DepthImage& depth, const RayTable& rays, double unit_mm);
/// The same into `cloud`, reusing its memory (a frame loop's: no fresh 4 MB every frame).
void backproject_into(const DepthImage& depth, const RayTable& rays, double unit_mm,
                      OrganizedCloud& cloud);
/// The same for depth already in mm as float (NaN or <= 0 = none).
OrganizedCloud backproject(const ImageF& depth_mm, const RayTable& rays);

/// Colours each valid point by projecting it into the colour image; `has_color` says which
/// points fell inside it (in front of the colour camera, inside the image).
struct CloudColors {
  std::vector<Rgb8> colors;
  std::vector<std::uint8_t> has_color;
};
CloudColors color_cloud(const OrganizedCloud& cloud, const ImageRgb& color,
                        const PinholeCamera& color_camera, const Eigen::Isometry3d& depth_to_color);

/// The colour pixel that a depth pixel with depth z (mm) maps to.
Eigen::Vector2d depth_pixel_to_color(const Eigen::Vector2d& depth_pixel, double z_mm,
                                     const PinholeCamera& depth_camera,
                                     const PinholeCamera& color_camera,
                                     const Eigen::Isometry3d& depth_to_color);

}  // namespace tofnav::camera
