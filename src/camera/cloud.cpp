#include "camera/cloud.hpp"

#include <cmath>
#include <limits>

namespace tofnav::camera {

std::size_t OrganizedCloud::valid_count() const {
  std::size_t n = 0;
  for (const auto& p : points) n += valid(p);
  return n;
}

RayTable::RayTable(const PinholeCamera& camera) : camera_(camera) {
  rays_.resize(static_cast<std::size_t>(camera.width) * camera.height);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d r = camera.ray(Eigen::Vector2d(x, y));
      rays_[static_cast<std::size_t>(y) * camera.width + x] = r.head<2>().cast<float>();
    }
}

namespace {

template <class Pixel, class ToMm>
void backproject_impl(const Image<Pixel>& depth, const RayTable& rays, ToMm to_mm,
                      OrganizedCloud& cloud) {
  const PinholeCamera& cam = rays.camera();
  cloud.width = depth.width;
  cloud.height = depth.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (depth.width != cam.width || depth.height != cam.height) {
    cloud.points.assign(depth.size(), Eigen::Vector3f(nan, nan, nan));
    return;
  }
  cloud.points.resize(depth.size());  // every point is written below (no fill first)
  for (int y = 0; y < depth.height; ++y) {
    const Pixel* row = depth.row(y);
    Eigen::Vector3f* out = cloud.points.data() + static_cast<std::size_t>(y) * depth.width;
    for (int x = 0; x < depth.width; ++x) {
      const float z = to_mm(row[x]);
      if (!(z > 0.0f)) {
        out[x] = {nan, nan, nan};
        continue;
      }
      const Eigen::Vector2f& r = rays.at(x, y);
      out[x] = {r.x() * z, r.y() * z, z};
    }
  }
}

}  // namespace

void backproject_into(const DepthImage& depth, const RayTable& rays, double unit_mm,
                      OrganizedCloud& cloud) {
  const float unit = static_cast<float>(unit_mm);
  backproject_impl(
      depth, rays, [unit](std::uint16_t v) { return v * unit; }, cloud);
}

OrganizedCloud backproject(const DepthImage& depth, const RayTable& rays, double unit_mm) {
  OrganizedCloud cloud;
  backproject_into(depth, rays, unit_mm, cloud);
  return cloud;
}

OrganizedCloud backproject(const ImageF& depth_mm, const RayTable& rays) {
  OrganizedCloud cloud;
  backproject_impl(
      depth_mm, rays, [](float v) { return v; }, cloud);
  return cloud;
}

CloudColors color_cloud(const OrganizedCloud& cloud, const ImageRgb& color,
                        const PinholeCamera& color_camera,
                        const Eigen::Isometry3d& depth_to_color) {
  CloudColors out;
  out.colors.assign(cloud.points.size(), Rgb8{});
  out.has_color.assign(cloud.points.size(), 0);
  if (color.width != color_camera.width || color.height != color_camera.height) return out;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!OrganizedCloud::valid(p)) continue;
    const Eigen::Vector3d q = depth_to_color * p.cast<double>();
    if (q.z() <= 0.0) continue;
    const Eigen::Vector2d px = color_camera.project(q);
    const long u = std::lround(px.x()), v = std::lround(px.y());
    if (u < 0 || v < 0 || u >= color.width || v >= color.height) continue;
    out.colors[i] = color(static_cast<int>(u), static_cast<int>(v));
    out.has_color[i] = 1;
  }
  return out;
}

Eigen::Vector2d depth_pixel_to_color(const Eigen::Vector2d& depth_pixel, double z_mm,
                                     const PinholeCamera& depth_camera,
                                     const PinholeCamera& color_camera,
                                     const Eigen::Isometry3d& depth_to_color) {
  return color_camera.project(depth_to_color * depth_camera.unproject(depth_pixel, z_mm));
}

}  // namespace tofnav::camera
