#pragma once
// Edge-preserving smoothing of ToF depth for noisy sensors (a pmd-class camera has 5-10 mm of
// noise on 2-5 mm pixels: its normals and ICP residuals are noise). A bilateral filter over
// the organised cloud: each valid pixel's depth becomes the weighted mean of the valid depths
// around it, weighted by pixel distance (Gaussian) and by their difference from the window's
// median against the local noise (Gaussian, `range_factor` sigmas), so depth edges (an
// instrument in front of the drapes) stay sharp. Points move along their rays; invalid pixels stay
// invalid.

#include <cstdint>
#include <functional>
#include <span>

#include "camera/cloud.hpp"

namespace tofnav::pose {

struct DenoiseParams {
  int radius_px = 2;              ///< window (2 r + 1)^2
  double spatial_sigma_px = 1.5;  ///< Gaussian over pixel distance
  double range_factor = 2.5;      ///< depth-difference Gaussian, x the noise at that depth
};

/// Smooths `cloud`; `noise_at(z)` is the 1-sigma depth noise (mm) at depth z (mm). With
/// `only` (one flag per pixel), only the flagged pixels are smoothed (their windows still
/// read every valid pixel); the others are copied.
camera::OrganizedCloud denoise_depth(const camera::OrganizedCloud& cloud,
                                     const std::function<double(double)>& noise_at,
                                     const DenoiseParams& params = {},
                                     std::span<const std::uint8_t> only = {});

/// The noise left after smoothing a flat, uniformly noisy surface, x the noise before:
/// sqrt(sum w^2) / sum w of the spatial kernel (white noise).
double denoised_noise_factor(const DenoiseParams& params = {});

}  // namespace tofnav::pose
