#include "segment/voxel_background.hpp"

#include <algorithm>
#include <cmath>

namespace tofnav::segment {
namespace {
constexpr std::int64_t kBits = 21;  // 2^21 voxels per axis, centred
constexpr std::int64_t kOffset = std::int64_t(1) << (kBits - 1);
constexpr std::int64_t kMask = (std::int64_t(1) << kBits) - 1;
}  // namespace

std::int64_t ReferenceVoxelBackground::key(const Eigen::Vector3d& p) const {
  const auto q = [&](double v) {
    return (static_cast<std::int64_t>(std::floor(v / params_.voxel_mm)) + kOffset) & kMask;
  };
  return (q(p.x()) << (2 * kBits)) | (q(p.y()) << kBits) | q(p.z());
}

Eigen::Vector3d ReferenceVoxelBackground::center(std::int64_t k) const {
  const auto c = [&](std::int64_t v) { return (double(v - kOffset) + 0.5) * params_.voxel_mm; };
  return {c((k >> (2 * kBits)) & kMask), c((k >> kBits) & kMask), c(k & kMask)};
}

void ReferenceVoxelBackground::learn(const camera::OrganizedCloud& cloud,
                                     const camera::PinholeCamera& camera,
                                     const Eigen::Isometry3d& camera_to_reference,
                                     const Image8* exclude) {
  const int stride = std::max(1, params_.stride_px);
  // Hits: voxels holding measured surface in this frame (counted once per frame). Neighbouring
  // pixels mostly fall into the same voxel, which is then already counted: the last key is
  // looked up once.
  std::int64_t last_key = -1;
  for (int y = 0; y < cloud.height; y += stride)
    for (int x = 0; x < cloud.width; x += stride) {
      const std::size_t i = std::size_t(y) * cloud.width + x;
      if (exclude && exclude->pixels[i]) continue;
      const Eigen::Vector3f& p = cloud.points[i];
      if (!camera::OrganizedCloud::valid(p)) continue;
      const std::int64_t k = key(camera_to_reference * p.cast<double>());
      if (k == last_key) continue;
      last_key = k;
      Voxel& v = voxels_[k];
      if (v.last_hit_frame != frames_) {
        v.last_hit_frame = frames_;
        if (v.hits < 65535) ++v.hits;
      }
    }
  // (Every voxel is visited below, after all of this frame's hits: its static state is
  // settled there, once its counts for the frame are final.)
  // Seen: the voxel is in view and the measured surface along its ray is not nearer than it.
  const Eigen::Isometry3d reference_to_camera = camera_to_reference.inverse();
  for (auto& [k, v] : voxels_) {
    if (v.last_hit_frame == frames_) {
      if (v.seen < 65535) ++v.seen;
      update_cover(k, v);
      continue;
    }
    const Eigen::Vector3d c = reference_to_camera * center(k);
    if (c.z() <= 0) continue;
    const Eigen::Vector2d px = camera.project(c);
    const long u = std::lround(px.x()), w = std::lround(px.y());
    if (u < 0 || w < 0 || u >= cloud.width || w >= cloud.height) continue;
    const std::size_t i = std::size_t(w) * cloud.width + std::size_t(u);
    if (exclude && exclude->pixels[i]) continue;
    const Eigen::Vector3f& m = cloud.points[i];
    if (!camera::OrganizedCloud::valid(m)) continue;
    // Measured surface clearly behind the voxel: the voxel is empty now (seen, no hit).
    if (m.z() > c.z() + params_.voxel_mm && v.seen < 65535) {
      ++v.seen;
      update_cover(k, v);
    }
  }
  ++frames_;
}

bool ReferenceVoxelBackground::is_background(const Voxel& v) const {
  return v.hits >= params_.min_hits && v.hits >= params_.min_hit_ratio * v.seen;
}

void ReferenceVoxelBackground::update_cover(std::int64_t k, Voxel& v) {
  const bool now = is_background(v);
  if (now == v.background) return;
  v.background = now;
  const Eigen::Vector3d c = center(k);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const std::int64_t n = key(c + params_.voxel_mm * Eigen::Vector3d(dx, dy, dz));
        if (now) {
          ++cover_[n];
        } else if (const auto it = cover_.find(n); it != cover_.end() && --it->second == 0) {
          cover_.erase(it);
        }
      }
}

std::size_t ReferenceVoxelBackground::background_voxel_count() const {
  std::size_t n = 0;
  for (const auto& [k, v] : voxels_) n += v.background;
  return n;
}

Image8 ReferenceVoxelBackground::foreground(const camera::OrganizedCloud& cloud,
                                            const Eigen::Isometry3d& camera_to_reference,
                                            const PixelBox* box) const {
  Image8 mask(cloud.width, cloud.height);
  const int x0 = box ? std::max(0, box->x0) : 0,
            x1 = box ? std::min(cloud.width, box->x1) : cloud.width;
  const int y0 = box ? std::max(0, box->y0) : 0,
            y1 = box ? std::min(cloud.height, box->y1) : cloud.height;
  // Neighbouring pixels mostly fall into the same voxel: the last key's answer is reused.
  std::int64_t last_key = -1;
  bool last_static = false;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(cloud.width) + std::size_t(x);
      const Eigen::Vector3f& p = cloud.points[i];
      if (!camera::OrganizedCloud::valid(p)) continue;
      const std::int64_t k = key(camera_to_reference * p.cast<double>());
      if (k != last_key) {
        last_key = k;
        last_static = cover_.count(k) > 0;
      }
      if (!last_static) mask.pixels[i] = 255;
    }
  }
  return mask;
}

}  // namespace tofnav::segment
