#include "pose/self_occlusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pose/projector.hpp"

namespace tofnav::pose {

void SelfOcclusion::compute(const Model& model, const Eigen::Isometry3d& model_to_camera,
                            const camera::PinholeCamera& camera,
                            const std::vector<std::uint32_t>* subset,
                            std::vector<std::uint8_t>& visible) {
  const std::size_t n = subset != nullptr ? subset->size() : model.points.size();
  visible.assign(n, 0);
  if (n == 0) return;
  // The spacing of the splatted points: the sampling step, wider for a thinned subset.
  const float spacing =
      float(model.sample_step_mm *
            std::sqrt(std::max(1.0, double(model.points.size()) / static_cast<double>(n))));
  const detail::Projector projector(camera);
  const Eigen::Matrix3f r = model_to_camera.linear().cast<float>();
  const Eigen::Vector3f t = model_to_camera.translation().cast<float>();
  points_.resize(n);
  normals_.resize(n);
  pixels_.assign(n, -1);
  int x0 = camera.width, y0 = camera.height, x1 = -1, y1 = -1;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = subset != nullptr ? (*subset)[k] : k;
    const Eigen::Vector3f p = r * model.points[i] + t;
    const Eigen::Vector3f normal = r * model.normals[i];
    int x, y;
    if (!projector.pixel(p, x, y)) continue;
    points_[k] = p;
    normals_[k] = normal;
    pixels_[k] = y * camera.width + x;
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
  if (x1 < 0) return;
  // Splat radius in pixels at the nearest depth (the largest footprint), at least one pixel.
  const int pad = 2;
  x0 = std::max(0, x0 - pad), y0 = std::max(0, y0 - pad);
  x1 = std::min(camera.width - 1, x1 + pad), y1 = std::min(camera.height - 1, y1 + pad);
  const int bw = x1 - x0 + 1, bh = y1 - y0 + 1;
  depth_.assign(static_cast<std::size_t>(bw) * bh, std::numeric_limits<float>::infinity());
  const float fx = float(camera.fx), fy = float(camera.fy);
  for (std::size_t k = 0; k < n; ++k) {
    if (pixels_[k] < 0) continue;
    const Eigen::Vector3f& p = points_[k];
    const int x = pixels_[k] % camera.width, y = pixels_[k] / camera.width;
    // A square splat half a spacing wide each way, at the point's depth.
    const float radius_px = 0.5f * spacing * fx / p.z();
    const int rx = std::clamp(static_cast<int>(std::ceil(radius_px - 0.5f)), 0, 6);
    const int ry =
        std::clamp(static_cast<int>(std::ceil(0.5f * spacing * fy / p.z() - 0.5f)), 0, 6);
    for (int v = std::max(y0, y - ry); v <= std::min(y1, y + ry); ++v) {
      float* row = &depth_[static_cast<std::size_t>(v - y0) * bw];
      for (int u = std::max(x0, x - rx); u <= std::min(x1, x + rx); ++u) {
        row[u - x0] = std::min(row[u - x0], p.z());
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (pixels_[k] < 0) continue;
    const Eigen::Vector3f& p = points_[k];
    if (normals_[k].dot(p) >= 0) continue;  // faces away
    const int x = pixels_[k] % camera.width, y = pixels_[k] / camera.width;
    const float front = depth_[static_cast<std::size_t>(y - y0) * bw + (x - x0)];
    // A slanted surface's own samples one spacing and one pixel away lie up to a spacing /
    // cos(incidence) nearer (capped at twice a spacing).
    const float cos_incidence = -normals_[k].dot(p) / p.norm();
    const float margin = spacing / std::max(cos_incidence, 0.5f) + p.z() / fx;
    visible[k] = p.z() <= front + margin ? 1 : 0;
  }
}

}  // namespace tofnav::pose
