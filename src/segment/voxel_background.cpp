#include "segment/voxel_background.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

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

Status validate(const VoxelBackgroundParams& v) {
  if (!(v.voxel_mm >= 1 && v.voxel_mm <= 1000)) return fail("voxel_mm: outside 1 ... 1000");
  if (v.min_hits < 1) return fail("min_hits: below 1");
  if (!(v.min_hit_ratio > 0 && v.min_hit_ratio <= 1)) return fail("min_hit_ratio: outside (0, 1]");
  if (v.stride_px < 1) return fail("stride_px: below 1");
  if (v.count_window < 2 || v.count_window > 65535)
    return fail("count_window: outside 2 ... 65535");
  if (v.evict_after < 1) return fail("evict_after: below 1");
  if (v.start_frames < 0) return fail("start_frames: negative");
  if (v.later_min_hits < 1) return fail("later_min_hits: below 1");
  return ok_status();
}

void ReferenceVoxelBackground::learn(const camera::OrganizedCloud& cloud,
                                     const camera::PinholeCamera& camera,
                                     const Eigen::Isometry3d& camera_to_reference,
                                     const Image8* exclude) {
  count_hits(cloud, camera_to_reference, exclude);
  count_seen(cloud, camera, camera_to_reference.inverse(), exclude);
  if (voxels_.size() > params_.max_voxels) enforce_cap();
  ++frames_;
}

void ReferenceVoxelBackground::count_hits(const camera::OrganizedCloud& cloud,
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
      const auto [at, created] = voxels_.try_emplace(k);
      Voxel& v = at->second;
      if (created) v.later = frames_ >= params_.start_frames;
      if (v.last_hit_frame != frames_) {
        v.last_hit_frame = frames_;
        if (v.hits < 65535) ++v.hits;
      }
    }
}

void ReferenceVoxelBackground::count_seen(const camera::OrganizedCloud& cloud,
                                          const camera::PinholeCamera& camera,
                                          const Eigen::Isometry3d& reference_to_camera,
                                          const Image8* exclude) {
  // Every voxel is visited here, after all of this frame's hits: its static state is settled
  // once its counts for the frame are final, and a voxel long unhit is dropped.
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    const std::int64_t k = it->first;
    Voxel& v = it->second;
    if (v.last_hit_frame == frames_) {
      add_seen(k, v);
      ++it;
      continue;
    }
    if (!v.background && frames_ - v.last_hit_frame > params_.evict_after) {
      it = voxels_.erase(it);  // not static, so it covers nothing
      continue;
    }
    ++it;
    // Seen: the voxel is in view and the measured surface along its ray is not nearer than it.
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
    if (m.z() > c.z() + params_.voxel_mm) add_seen(k, v);
  }
}

void ReferenceVoxelBackground::add_seen(std::int64_t k, Voxel& v) {
  if (v.seen < 65535) ++v.seen;
  // Forgetting: at the window, both counts are halved (hits rounded up, so that the static
  // share does not drop below the threshold by rounding alone).
  if (v.seen >= std::clamp(params_.count_window, 2, 65535)) {
    v.hits = std::uint16_t((v.hits + 1) / 2);
    v.seen = std::uint16_t(v.seen / 2);
  }
  update_cover(k, v);
}

void ReferenceVoxelBackground::enforce_cap() {
  // The voxels that are not background, the longest unhit first, until 7/8 of the cap is left
  // (so that the cap is not enforced again on every frame).
  std::vector<std::pair<std::int32_t, std::int64_t>> unhit;  // last hit frame, key
  for (const auto& [k, v] : voxels_)
    if (!v.background) unhit.emplace_back(v.last_hit_frame, k);
  const std::size_t keep = params_.max_voxels - params_.max_voxels / 8;
  const std::size_t excess = voxels_.size() > keep ? voxels_.size() - keep : 0;
  const std::size_t drop = std::min(excess, unhit.size());
  if (drop == 0) return;
  std::nth_element(unhit.begin(), unhit.begin() + std::ptrdiff_t(drop - 1), unhit.end());
  for (std::size_t n = 0; n < drop; ++n) voxels_.erase(unhit[n].second);
}

bool ReferenceVoxelBackground::is_background(const Voxel& v) const {
  return v.hits >= (v.later ? params_.later_min_hits : params_.min_hits) &&
         v.hits >= params_.min_hit_ratio * v.seen;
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
