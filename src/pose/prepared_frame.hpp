#pragma once
// Stage 1 of the tracker: the frame prepared for tracking. Its depth noise is measured
// (NoiseProfile); a noisy frame (a pmd-class sensor) is averaged over time per pixel while it
// holds still (TemporalDepthFilter), its mixed pixels are moved onto the surface in front
// (mixed_pixels.hpp) and it is smoothed edge-preservingly (denoise.hpp). The tolerances follow
// the noise left.

#include "camera/cloud.hpp"
#include "pose/noise_profile.hpp"
#include "pose/temporal.hpp"

namespace tofnav::pose {

struct TrackerParams;

struct PreparedFrame {
  explicit PreparedFrame(const camera::OrganizedCloud& frame) : raw(&frame), profile(frame) {}

  const camera::OrganizedCloud* raw = nullptr;  ///< the frame as measured (the caller's)
  NoiseProfile profile;                         ///< its noise by depth, as measured
  double raw_noise_mm = 0;                      ///< the noise over the working volume, as measured
  double noise_scale = 1;           ///< noise left / noise as measured (smoothing, averaging)
  bool smoothed = false;            ///< noisy: averaged, unmixed and smoothed as below
  int mixed_pixels = 0;             ///< pixels found mixed and moved
  camera::OrganizedCloud unmixed;   ///< the frame with its mixed pixels moved (not averaged)
  camera::OrganizedCloud averaged;  ///< the mean over time (its mixed pixels moved)
  camera::OrganizedCloud unmoved;   ///< `averaged` before its mixed pixels were moved
  camera::OrganizedCloud smooth;    ///< the depth smoothed

  /// The frame as measured, or with its mixed pixels moved.
  const camera::OrganizedCloud& measured() const { return unmixed.points.empty() ? *raw : unmixed; }
  /// The depth detection and verification read: smoothed when noisy.
  const camera::OrganizedCloud& cloud() const { return smoothed ? smooth : *raw; }
  /// The depth ICP fits on a noisy frame (TrackerParams::icp_on_raw).
  const camera::OrganizedCloud& fit_cloud(bool icp_on_averaged) const;
  /// `fit_cloud` before its mixed pixels were moved; nullptr when none were moved in it.
  const camera::OrganizedCloud* fit_unmoved(bool icp_on_averaged) const;
  /// The noise over the working volume left in `cloud()`.
  double noise_mm() const { return noise_scale * raw_noise_mm; }
  /// The noise left at depth z.
  double noise_at(double z_mm) const { return noise_scale * profile.at(z_mm); }
};

/// Prepares `raw` (taken at `t_ms`); `temporal` keeps the average over time across frames
/// (reset on a frame that is not noisy).
PreparedFrame prepare_frame(const camera::OrganizedCloud& raw, double t_ms,
                            const TrackerParams& params, TemporalDepthFilter& temporal);

}  // namespace tofnav::pose
