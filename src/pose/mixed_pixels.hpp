#pragma once
// Mixed ("flying") pixels of a ToF depth image: a pixel on an object's outline receives light
// from the object and from what lies behind it, and measures a depth in between (the phasors
// add up), off both surfaces. On a thin part a few pixels wide they are a large share of its
// pixels, and always lie behind it: paired with the model by depth they pull a fit away from
// the camera. Left out instead, the outline is lost with them (a fit slides along a thin
// part whose sides are gone); moved onto the surface in front they keep it. On a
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

/// Per pixel, the depth of the surface in front of a mixed pixel (its nearer neighbour along
/// the jump), 0 for the others. `noise_at(z)` is one frame's 1-sigma depth noise at depth z;
/// with `counts` (samples averaged per pixel, see TemporalDepthFilter) a pixel's noise is
/// that / sqrt(count).
std::vector<float> mixed_pixels(const camera::OrganizedCloud& cloud,
                                const std::function<double(double)>& noise_at,
                                const MixedPixelParams& params = {},
                                std::span<const std::uint8_t> counts = {});

/// Moves each mixed pixel of `cloud` along its ray onto the surface in front (`front`, from
/// mixed_pixels): the outline keeps its extent, without the blend's depth behind the object.
/// Returns how many were moved.
std::size_t move_to_front(camera::OrganizedCloud& cloud, const std::vector<float>& front);

}  // namespace tofnav::pose
