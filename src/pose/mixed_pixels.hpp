#pragma once
// Mixed ("flying") pixels of a ToF depth image: a pixel on an object's outline receives light
// from the object and from what lies behind it, and measures a depth in between (the phasors
// add up), off both surfaces. On a thin part a few pixels wide they are a large share of its
// pixels, and always lie behind it: paired with the model by depth they pull a fit away from
// the camera, and in verification they are free space in front of the background. On a
// noisy sensor no gate tells them from noise, so they are found by their neighbours: a pixel
// is mixed when, along one of four directions, its two neighbours differ by a jump (well
// above the noise) and it lies between them, clear of both, while the surface beyond the far
// neighbour is flat (a steep surface continues its slope there; a jump does not). Where that
// pixel is unknown (the image border, an invalid pixel) a jump is assumed.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "camera/cloud.hpp"

namespace tofnav::pose {

struct MixedPixelParams {
  double min_jump_mm = 25;       ///< the neighbours differ by at least this ...
  double jump_noise = 6.0;       ///< ... and this x the noise
  double clear_noise = 2.0;      ///< the pixel lies this many sigmas from each neighbour
  double far_flat_share = 0.35;  ///< beyond the far neighbour the depth changes < this x the jump
};

/// One flag per pixel, 1 = mixed. `noise_at(z)` is one frame's 1-sigma depth noise at depth z;
/// with `counts` (samples averaged per pixel, see TemporalDepthFilter) a pixel's noise is
/// that / sqrt(count).
std::vector<std::uint8_t> mixed_pixels(const camera::OrganizedCloud& cloud,
                                       const std::function<double(double)>& noise_at,
                                       const MixedPixelParams& params = {},
                                       std::span<const std::uint8_t> counts = {});

/// `cloud` with the flagged pixels invalid (NaN); returns how many were flagged.
std::size_t invalidate(camera::OrganizedCloud& cloud, const std::vector<std::uint8_t>& flags);

}  // namespace tofnav::pose
