#pragma once
// Depth noise (mm, 1 sigma) of one frame as a function of depth: the median absolute second
// difference of depth along rows at spread-out pixels, per 100 mm depth bin (robust to edges;
// sqrt(6) relates it to sigma, 1.4826 the median absolute deviation to sigma). ToF noise grows
// with distance and falls with amplitude: a far, dark wall must not set the tolerance for an
// instrument at arm's length.

#include <array>

#include "camera/cloud.hpp"

namespace tofnav::pose {

class NoiseProfile {
 public:
  explicit NoiseProfile(const camera::OrganizedCloud& cloud);
  /// The noise at depth z: the nearest bins with enough samples (0 when none).
  double at(double z_mm) const;
  /// The noise over the working volume (depth <= max_mm), sample-weighted.
  double within(double max_mm) const;

 private:
  static constexpr int kBins = 40;
  static constexpr float kBinMm = 100;
  std::array<double, kBins> sigma_{};
  std::array<int, kBins> count_{};
};

}  // namespace tofnav::pose
