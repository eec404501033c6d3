#include "pipeline/instrument_checks.hpp"

#include <algorithm>
#include <cmath>

namespace tofnav::pipeline {
namespace {

/// Calls f(index, point in the camera) for the model's verification points (all points when
/// it has none) in front of the camera.
template <class F>
void for_each_verify_point(const pose::Model& model, const Eigen::Isometry3d& model_to_camera,
                           F&& f) {
  const auto& indices = model.verify_points;
  const std::size_t n = indices.empty() ? model.points.size() : indices.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = indices.empty() ? k : indices[k];
    const Eigen::Vector3d p = model_to_camera * model.points[i].cast<double>();
    if (p.z() > 1.0) f(i, p);
  }
}

}  // namespace

Image8 instrument_pixels(const pose::Model& model, const Eigen::Isometry3d& model_to_camera,
                         const camera::PinholeCamera& camera, double margin_mm) {
  Image8 mask(camera.width, camera.height);
  for_each_verify_point(model, model_to_camera, [&](std::size_t, const Eigen::Vector3d& p) {
    const Eigen::Vector2d px = camera.project(p);
    const int r = static_cast<int>(std::ceil(margin_mm * camera.fx / p.z()));
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    if (u + r < 0 || v + r < 0 || u - r >= camera.width || v - r >= camera.height) return;
    for (int y = std::max(0, v - r); y <= std::min(camera.height - 1, v + r); ++y) {
      std::uint8_t* row = mask.row(y);
      for (int x = std::max(0, u - r); x <= std::min(camera.width - 1, u + r); ++x) row[x] = 255;
    }
  });
  return mask;
}

std::optional<double> foreground_share(const pose::Model& model,
                                       const Eigen::Isometry3d& model_to_camera,
                                       const camera::OrganizedCloud& cloud,
                                       const camera::PinholeCamera& camera,
                                       const Image8& foreground, double tolerance_mm) {
  int supported = 0, on_foreground = 0;
  for_each_verify_point(model, model_to_camera, [&](std::size_t i, const Eigen::Vector3d& p) {
    const Eigen::Vector3d normal = model_to_camera.linear() * model.normals[i].cast<double>();
    if (normal.dot(p.normalized()) > -0.05) return;  // faces away from the camera
    const Eigen::Vector2d px = camera.project(p);
    const long u = std::lround(px.x()), v = std::lround(px.y());
    if (u < 0 || v < 0 || u >= cloud.width || v >= cloud.height) return;
    const std::size_t j = std::size_t(v) * cloud.width + std::size_t(u);
    const Eigen::Vector3f& m = cloud.points[j];
    if (!camera::OrganizedCloud::valid(m) || std::abs(m.z() - p.z()) > tolerance_mm) return;
    ++supported;
    on_foreground += foreground.pixels[j] != 0;
  });
  if (supported == 0) return std::nullopt;
  return double(on_foreground) / supported;
}

segment::PixelBox foreground_share_box(const pose::Model& model,
                                       const Eigen::Isometry3d& model_to_camera,
                                       const camera::PinholeCamera& camera) {
  long x0 = camera.width, y0 = camera.height, x1 = -1, y1 = -1;
  for_each_verify_point(model, model_to_camera, [&](std::size_t, const Eigen::Vector3d& p) {
    const Eigen::Vector2d px = camera.project(p);
    const long u = std::lround(px.x()), v = std::lround(px.y());
    x0 = std::min(x0, u);
    y0 = std::min(y0, v);
    x1 = std::max(x1, u);
    y1 = std::max(y1, v);
  });
  if (x1 < x0) return {};
  const auto clamp = [](long v, long hi) { return static_cast<int>(std::clamp(v, -1L, hi + 1)); };
  return {clamp(x0 - 1, camera.width), clamp(y0 - 1, camera.height), clamp(x1 + 2, camera.width),
          clamp(y1 + 2, camera.height)};
}

}  // namespace tofnav::pipeline
