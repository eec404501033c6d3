#include "pose/mixed_pixels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pose/noise_bins.hpp"

namespace tofnav::pose {

std::vector<float> mixed_pixels(const camera::OrganizedCloud& cloud,
                                const std::function<double(double)>& noise_at,
                                const MixedPixelParams& params,
                                std::span<const std::uint8_t> counts) {
  const int w = cloud.width, h = cloud.height;
  const std::size_t n = cloud.points.size();
  std::vector<float> out(n, 0.0f);
  if (n == 0 || static_cast<std::size_t>(w) * static_cast<std::size_t>(h) != n) return out;
  const bool have_counts = counts.size() == n;
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const auto z_at = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h) return kNaN;
    return cloud.points[static_cast<std::size_t>(y) * w + x].z();
  };
  NoiseBins noise(noise_at);
  constexpr int kDirections[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const float z = cloud.points[i].z();
      if (!(z == z) || !(z > 0)) continue;
      double sigma = noise(z);
      if (have_counts && counts[i] > 1) sigma /= std::sqrt(static_cast<double>(counts[i]));
      const double min_jump = std::max(params.min_jump_mm, params.jump_noise * sigma);
      const double clear = params.clear_noise * sigma;
      for (const auto& d : kDirections) {
        const float a = z_at(x - d[0], y - d[1]), b = z_at(x + d[0], y + d[1]);
        if (!(a == a) || !(b == b)) continue;
        const float lo = std::min(a, b), hi = std::max(a, b);
        if (hi - lo < min_jump || z - lo < clear || hi - z < clear) continue;
        // Beyond the far neighbour: flat (a jump), not the slope going on (a steep surface).
        const int s = b > a ? 1 : -1;
        const float beyond = z_at(x + 2 * s * d[0], y + 2 * s * d[1]);
        if (beyond == beyond && std::abs(beyond - hi) >= params.far_flat_share * (hi - lo))
          continue;
        out[i] = lo;
        break;
      }
    }
  }
  return out;
}

std::size_t move_to_front(camera::OrganizedCloud& cloud, const std::vector<float>& front) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < cloud.points.size() && i < front.size(); ++i) {
    const float z = cloud.points[i].z();
    if (!(front[i] > 0) || !(z > 0)) continue;
    cloud.points[i] *= front[i] / z;
    ++count;
  }
  return count;
}

}  // namespace tofnav::pose
