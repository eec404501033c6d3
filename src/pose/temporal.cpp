#include "pose/temporal.hpp"

#include <algorithm>
#include <cmath>

#include "pose/noise_bins.hpp"

namespace tofnav::pose {

TemporalDepthFilter::TemporalDepthFilter(const TemporalParams& params) : params_(params) {
  params_.frames = std::clamp(params_.frames, 1, 255);
}

void TemporalDepthFilter::reset() {
  width_ = height_ = head_ = 0;
  history_.clear();
  sum_.clear();
  count_.clear();
  noise_factor_ = 1.0;
}

camera::OrganizedCloud TemporalDepthFilter::apply(const camera::OrganizedCloud& cloud, double t_ms,
                                                  const std::function<double(double)>& noise_at) {
  const std::size_t n = cloud.points.size();
  const int frames = params_.frames;
  if (cloud.width != width_ || cloud.height != height_ || count_.size() != n ||
      !(std::abs(t_ms - last_t_ms_) <= params_.max_gap_ms)) {
    reset();
    width_ = cloud.width;
    height_ = cloud.height;
    history_.assign(static_cast<std::size_t>(frames) * n, 0.0f);
    sum_.assign(n, 0.0);
    count_.assign(n, 0);
  }
  last_t_ms_ = t_ms;

  // 1. Each pixel's difference from its mean, and the noise at its depth (per 50 mm bin).
  std::vector<float> diff(n, 0.0f), sigma(n, 0.0f);
  NoiseBins noise(noise_at);
  for (std::size_t i = 0; i < n; ++i) {
    const float z = cloud.points[i].z();
    if (!camera::OrganizedCloud::valid(cloud.points[i]) || !(z > 0)) continue;
    sigma[i] = noise(z);
    if (count_[i] > 0) diff[i] = z - static_cast<float>(sum_[i] / count_[i]);
  }

  // 2. Keep averaging, or start over; the output is the mean.
  const std::vector<std::uint8_t> had = count_;  // the counts before this frame
  camera::OrganizedCloud out = cloud;
  double factor_sum = 0;
  std::size_t valid = 0;
  const auto slot = static_cast<std::size_t>(head_) * n;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
      const Eigen::Vector3f& p = cloud.points[i];
      const float z = p.z();
      if (!camera::OrganizedCloud::valid(p) || !(z > 0)) {
        count_[i] = 0;
        sum_[i] = 0;
        continue;
      }
      bool keep = had[i] > 0 && sigma[i] > 0;
      if (keep) {
        const double spread = sigma[i] * std::sqrt(1.0 + 1.0 / had[i]);
        keep = std::abs(diff[i]) <= params_.pixel_gate * spread;
        if (keep) {
          double d = 0;
          int m = 0;
          for (int v = std::max(0, y - 1); v <= std::min(height_ - 1, y + 1); ++v) {
            for (int u = std::max(0, x - 1); u <= std::min(width_ - 1, x + 1); ++u) {
              const std::size_t j = static_cast<std::size_t>(v) * width_ + u;
              if (had[j] == 0 || sigma[j] <= 0) continue;
              d += diff[j];
              ++m;
            }
          }
          if (m >= 3) keep = std::abs(d / m) <= params_.local_gate * spread / std::sqrt(m);
        }
      }
      if (!keep) {
        count_[i] = 0;
        sum_[i] = 0;
      }
      // The ring's slot at head_ is the oldest sample: in the window only when it is full.
      if (count_[i] == frames) {
        sum_[i] -= history_[slot + i];
      } else {
        ++count_[i];
      }
      history_[slot + i] = z;
      sum_[i] += z;
      const double mean = sum_[i] / count_[i];
      out.points[i] = p * static_cast<float>(mean / z);
      factor_sum += 1.0 / std::sqrt(static_cast<double>(count_[i]));
      ++valid;
    }
  }
  head_ = (head_ + 1) % frames;
  noise_factor_ = valid > 0 ? factor_sum / static_cast<double>(valid) : 1.0;
  return out;
}

}  // namespace tofnav::pose
