#pragma once
// A frame's depth noise looked up by depth: the noise function (a profile measured on the
// frame, costly to evaluate per pixel) evaluated once per 50 mm depth bin, at its middle, when
// a pixel first needs it.

#include <algorithm>
#include <cstddef>
#include <functional>
#include <vector>

namespace tofnav::pose {

class NoiseBins {
 public:
  static constexpr float kBinMm = 50;

  /// `noise_at(z)`: 1-sigma depth noise (mm) at depth z (mm); referenced, not copied.
  explicit NoiseBins(const std::function<double(double)>& noise_at) : noise_at_(noise_at) {}

  /// The noise of the bin of depth z (mm, > 0; bins beyond 50 m share the last).
  float operator()(float z) {
    const auto bin = static_cast<std::size_t>(std::min(z / kBinMm, 1000.0f));
    if (bin >= sigma_.size()) sigma_.resize(bin + 1, -1.0f);
    if (sigma_[bin] < 0) sigma_[bin] = static_cast<float>(noise_at_((bin + 0.5) * kBinMm));
    return sigma_[bin];
  }

 private:
  const std::function<double(double)>& noise_at_;
  std::vector<float> sigma_;
};

}  // namespace tofnav::pose
