#include "pose/prepared_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "pose/denoise.hpp"
#include "pose/mixed_pixels.hpp"
#include "pose/tracker_params.hpp"

namespace tofnav::pose {
namespace {

/// Mixed pixels moved onto the surface in front: in the mean over time when there is one
/// (keeping it unmoved for the fallback), else in a copy of the frame.
void move_mixed(PreparedFrame& f, const TrackerParams& params,
                const TemporalDepthFilter& temporal) {
  const auto noise_at = [&f](double z) { return f.profile.at(z); };
  if (f.averaged.points.empty()) {
    f.unmixed = *f.raw;
    f.mixed_pixels = static_cast<int>(
        move_to_front(f.unmixed, mixed_pixels(f.unmixed, noise_at, params.noisy.mixed)));
    return;
  }
  if (params.noisy.unmoved_fallback) f.unmoved = f.averaged;
  f.mixed_pixels = static_cast<int>(move_to_front(
      f.averaged, mixed_pixels(f.averaged, noise_at, params.noisy.mixed, temporal.counts())));
}

/// Pixels averaged over the whole window are smoothed less (less noise left to smooth, the
/// detail of a cup a few pixels wide kept). The tolerances follow the larger noise left: of
/// one frame smoothed, or of the window's mean smoothed less.
void smooth_averaged(PreparedFrame& f, const TrackerParams& params,
                     const TemporalDepthFilter& temporal) {
  const auto noise_at = [&f](double z) { return f.profile.at(z); };
  const std::span<const std::uint8_t> counts = temporal.counts();
  std::vector<std::uint8_t> full(counts.size()), partial(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    full[i] = counts[i] >= temporal.window();
    partial[i] = !full[i];
  }
  f.smooth = denoise_depth(f.averaged, noise_at, params.noisy.denoise, partial);
  const camera::OrganizedCloud fine =
      denoise_depth(f.averaged, noise_at, params.noisy.denoise_averaged, full);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (full[i]) f.smooth.points[i] = fine.points[i];
  }
  f.noise_scale = std::max(f.noise_scale, denoised_noise_factor(params.noisy.denoise_averaged) /
                                              std::sqrt(temporal.window()));
}

}  // namespace

const camera::OrganizedCloud& PreparedFrame::fit_cloud(bool icp_on_averaged) const {
  return averaged.points.empty() || !icp_on_averaged ? measured() : averaged;
}

const camera::OrganizedCloud* PreparedFrame::fit_unmoved(bool icp_on_averaged) const {
  if (!averaged.points.empty() && icp_on_averaged) {
    return unmoved.points.empty() ? nullptr : &unmoved;
  }
  return unmixed.points.empty() ? nullptr : raw;
}

PreparedFrame prepare_frame(const camera::OrganizedCloud& raw, double t_ms,
                            const TrackerParams& params, TemporalDepthFilter& temporal) {
  PreparedFrame f(raw);
  f.raw_noise_mm = f.profile.within(params.max_depth_mm);
  if (params.noisy.above_mm <= 0 || f.raw_noise_mm <= params.noisy.above_mm) {
    temporal.reset();
    return f;
  }
  const auto noise_at = [&f](double z) { return f.profile.at(z); };
  if (params.noisy.temporal.frames > 1) f.averaged = temporal.apply(raw, t_ms, noise_at);
  if (params.noisy.move_mixed_pixels) move_mixed(f, params, temporal);
  f.noise_scale = denoised_noise_factor(params.noisy.denoise);
  if (f.averaged.points.empty()) {
    f.smooth = denoise_depth(f.measured(), noise_at, params.noisy.denoise);
  } else {
    smooth_averaged(f, params, temporal);
  }
  f.smoothed = !f.smooth.points.empty();
  return f;
}

}  // namespace tofnav::pose
