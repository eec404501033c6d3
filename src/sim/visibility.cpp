#include "sim/visibility.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

namespace tofnav::sim {

PixelBox object_pixel_box(const Raycaster& raycaster, const camera::PinholeCamera& camera,
                          const Eigen::Isometry3d& camera_to_world, int object) {
  const Eigen::AlignedBox3d world = raycaster.world_bounds(object);
  PixelBox full{0, 0, camera.width - 1, camera.height - 1};
  if (world.isEmpty()) return PixelBox{};
  const Eigen::Isometry3d world_to_camera = camera_to_world.inverse();
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p =
        world_to_camera * world.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
    if (p.z() < 1.0) return full;
    const double u = camera.fx * p.x() / p.z() + camera.cx,
                 v = camera.fy * p.y() / p.z() + camera.cy;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  PixelBox b{static_cast<int>(std::floor(u0)) - 1, static_cast<int>(std::floor(v0)) - 1,
             static_cast<int>(std::ceil(u1)) + 1, static_cast<int>(std::ceil(v1)) + 1};
  b.x0 = std::max(b.x0, 0), b.y0 = std::max(b.y0, 0);
  b.x1 = std::min(b.x1, camera.width - 1), b.y1 = std::min(b.y1, camera.height - 1);
  return b;
}

Visibility measure_visibility(const Raycaster& raycaster, const camera::PinholeCamera& camera,
                              const Eigen::Isometry3d& camera_to_world, int object, double sub_px,
                              int step, const Image8* mask) {
  const PixelBox box = object_pixel_box(raycaster, camera, camera_to_world, object);
  if (box.empty()) return {};
  step = std::max(step, 1);
  const Eigen::Matrix3f r = camera_to_world.linear().cast<float>();
  const Eigen::Vector3f origin = camera_to_world.translation().cast<float>();
  const int rows = (box.y1 - box.y0) / step + 1;
  auto count_rows = [&](const tbb::blocked_range<int>& range, Visibility acc) {
    std::vector<Eigen::Vector3f> dirs;
    std::vector<Hit> alone, full;
    std::vector<int> xs;
    for (int ri = range.begin(); ri < range.end(); ++ri) {
      const int y = box.y0 + ri * step;
      dirs.clear();
      xs.clear();
      for (int x = box.x0; x <= box.x1; x += step) {
        // The object is the first surface on the mask's ray: it covers the pixel, seen.
        if (mask && (*mask)(x, y) == object + 1) {
          ++acc.covered;
          ++acc.visible;
          continue;
        }
        dirs.push_back(r * pixel_ray(camera, x + sub_px, y + sub_px).normalized().cast<float>());
        xs.push_back(x);
      }
      const int n = static_cast<int>(dirs.size());
      alone.resize(dirs.size());
      raycaster.intersect_object(object, origin, dirs.data(), n, alone.data());
      if (!mask) {
        full.resize(dirs.size());
        raycaster.intersect(origin, dirs.data(), n, full.data());
      }
      for (int i = 0; i < n; ++i) {
        if (!alone[i].hit()) continue;
        ++acc.covered;
        const bool first = mask ? (*mask)(xs[i], y) == object + 1 : full[i].object == object;
        if (first) ++acc.visible;
      }
    }
    return acc;
  };
  return tbb::parallel_reduce(tbb::blocked_range<int>(0, rows, 4), Visibility{}, count_rows,
                              [](Visibility a, const Visibility& b) {
                                a.covered += b.covered;
                                a.visible += b.visible;
                                return a;
                              });
}

}  // namespace tofnav::sim
