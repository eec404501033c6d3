#pragma once
// Temporal averaging of ToF depth for noisy sensors. A ToF pixel's noise is temporal (shot
// noise of the correlation samples): where the scene holds still, the mean of the last few
// frames has 1/sqrt(n) of it, and spatial smoothing cannot do that without flattening detail.
// Each pixel keeps its last `frames` depths and outputs their mean, and starts over (one
// sample) when the new depth leaves what the noise allows: the pixel alone beyond
// `pixel_gate` sigmas of the mean (an edge, a flying pixel, a jump), or the 3x3 neighbourhood
// moving together beyond `local_gate` sigmas of its mean difference (a surface sliding along
// the line of sight, which one pixel's noise hides). Invalid pixels stay invalid and forget
// their past; nothing is filled in from history. Points move along their rays.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "camera/cloud.hpp"

namespace tofnav::pose {

struct TemporalParams {
  int frames = 4;           ///< samples averaged at most (<= 1: off)
  double pixel_gate = 3.0;  ///< sigmas of one pixel's difference from its mean
  double local_gate = 3.0;  ///< sigmas of the 3x3 neighbourhood's mean difference
  double max_gap_ms = 250;  ///< a longer pause between frames starts every pixel over
};

class TemporalDepthFilter {
 public:
  explicit TemporalDepthFilter(const TemporalParams& params = {});

  /// The averaged cloud; `noise_at(z)` is the 1-sigma temporal depth noise (mm) at depth z.
  /// A cloud of another size than the last, or one after a pause, starts every pixel over.
  camera::OrganizedCloud apply(const camera::OrganizedCloud& cloud, double t_ms,
                               const std::function<double(double)>& noise_at);
  void reset();
  /// Samples averaged at most (TemporalParams::frames, clamped to 1-255).
  int window() const { return params_.frames; }
  /// Samples averaged per pixel in the last output (0 = invalid).
  std::span<const std::uint8_t> counts() const { return count_; }
  /// The noise left over the valid pixels of the last output, x the noise of one frame:
  /// mean of 1 / sqrt(count).
  double noise_factor() const { return noise_factor_; }

 private:
  TemporalParams params_;
  int width_ = 0, height_ = 0, head_ = 0;
  double last_t_ms_ = 0;
  std::vector<float> history_;  ///< frames x pixels, ring over frames
  std::vector<double> sum_;
  std::vector<std::uint8_t> count_;
  double noise_factor_ = 1.0;
};

}  // namespace tofnav::pose
