#include "pose/noise_profile.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace tofnav::pose {

NoiseProfile::NoiseProfile(const camera::OrganizedCloud& cloud) {
  const int step = std::max(1, static_cast<int>(cloud.points.size() / 4000));
  std::vector<std::vector<float>> bins(kBins);
  for (std::size_t i = 1; i + 1 < cloud.points.size(); i += static_cast<std::size_t>(step)) {
    const float a = cloud.points[i - 1].z(), b = cloud.points[i].z(), c = cloud.points[i + 1].z();
    if (!(a == a && b == b && c == c)) continue;
    const int bin = std::clamp(static_cast<int>(b / kBinMm), 0, kBins - 1);
    bins[static_cast<std::size_t>(bin)].push_back(std::abs(a - 2.0f * b + c));
  }
  for (std::size_t k = 0; k < kBins; ++k) {
    auto& d = bins[k];
    count_[k] = static_cast<int>(d.size());
    if (d.size() < 8) continue;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    sigma_[k] = 1.4826 * d[d.size() / 2] / std::sqrt(6.0);
  }
}

double NoiseProfile::at(double z_mm) const {
  const int bin = std::clamp(static_cast<int>(z_mm / kBinMm), 0, kBins - 1);
  for (int r = 0; r < kBins; ++r) {
    double sum = 0;
    int n = 0;
    for (int k : {bin - r, bin + r}) {
      if (k < 0 || k >= kBins || count_[static_cast<std::size_t>(k)] < 8) continue;
      sum += sigma_[static_cast<std::size_t>(k)] * count_[static_cast<std::size_t>(k)];
      n += count_[static_cast<std::size_t>(k)];
      if (r == 0) break;
    }
    if (n >= 20) return sum / n;
  }
  return 0.0;
}

double NoiseProfile::within(double max_mm) const {
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < kBins && static_cast<float>(k) * kBinMm < max_mm; ++k) {
    if (count_[k] < 8) continue;
    sum += sigma_[k] * count_[k];
    n += count_[k];
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace tofnav::pose
