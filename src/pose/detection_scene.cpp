#include "pose/detection_scene.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace tofnav::pose {
namespace {

/// 0 on pixels with a 4-neighbour missing or farther than 10 mm + 1 % of their depth, else a
/// large distance; invalid pixels too (they are never near).
void mark_depth_edges(const camera::OrganizedCloud& cloud, std::vector<float>& dist) {
  const int w = cloud.width, h = cloud.height;
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 32), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const Eigen::Vector3f* row = cloud.points.data() + static_cast<std::size_t>(y) * w;
      float* out = dist.data() + static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const float z = row[x].z();
        if (!(z == z)) continue;
        const float gap = 10.0f + 0.01f * z;
        auto step = [&](float zn) { return !(zn == zn) || std::abs(zn - z) > gap; };
        if ((x + 1 < w && step(row[x + 1].z())) || (x > 0 && step(row[x - 1].z())) ||
            (y + 1 < h && step(row[x + w].z())) || (y > 0 && step(row[x - w].z()))) {
          out[x] = 0;
        }
      }
    }
  });
}

/// City-block distance transform in place, separably (exact, as the two-pass chamfer): along
/// the columns (vectorised over a row), then along each row (rows in parallel).
void chamfer(std::vector<float>& dist, int w, int h) {
  for (int y = 1; y < h; ++y) {
    float* d = dist.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) d[x] = std::min(d[x], d[x - w] + 1);
  }
  for (int y = h - 2; y >= 0; --y) {
    float* d = dist.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) d[x] = std::min(d[x], d[x + w] + 1);
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, h, 32), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      float* d = dist.data() + static_cast<std::size_t>(y) * w;
      float run = 1e9f;
      for (int x = 0; x < w; ++x) d[x] = run = std::min(d[x], run + 1);
      run = 1e9f;
      for (int x = w - 1; x >= 0; --x) d[x] = run = std::min(d[x], run + 1);
    }
  });
}

}  // namespace

std::vector<std::uint8_t> near_depth_edges(const camera::OrganizedCloud& cloud, double fx,
                                           double radius_mm) {
  const int w = cloud.width, h = cloud.height;
  std::vector<float> dist(cloud.points.size(), 1e9f);
  mark_depth_edges(cloud, dist);
  chamfer(dist, w, h);
  std::vector<std::uint8_t> near(cloud.points.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, near.size(), 16384),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i < r.end(); ++i) {
                        const float z = cloud.points[i].z();
                        if (z == z) near[i] = dist[i] <= float(radius_mm * fx / z) ? 1 : 0;
                      }
                    });
  return near;
}

DetectionScene::DetectionScene(const camera::OrganizedCloud& cloud, double fx,
                               const NormalParams& params, double edge_radius_mm)
    : cloud_(cloud),
      fx_(fx),
      params_(params),
      edge_radius_mm_(edge_radius_mm),
      state_(cloud.points.size(), 0),
      normals_(cloud.points.size()) {
  if (edge_radius_mm > 0) near_ = near_depth_edges(cloud, fx, edge_radius_mm);
}

const Eigen::Vector3f* DetectionScene::normal(int x, int y) {
  const std::size_t i = static_cast<std::size_t>(y) * cloud_.width + x;
  if (state_[i] == 0) {
    normals_[i] = normal_at(cloud_, x, y, fx_, params_);
    state_[i] = normals_[i].allFinite() ? 1 : 2;
  }
  return state_[i] == 1 ? &normals_[i] : nullptr;
}

}  // namespace tofnav::pose
