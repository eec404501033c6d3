#pragma once
// The ToF distance calibration procedure, shared by `tofnav calibrate distance | rig
// --distance-correction` and the in-process tests: planes of known pose in depth frames (a
// board found in the amplitude image, or a simulated object's true pose) -> (measured, true)
// radial distance samples -> the fitted DistanceCorrection and its residuals before / after.

#include <functional>
#include <string>
#include <vector>

#include "calib/board.hpp"
#include "calib/detect.hpp"
#include "calib/distance_correction.hpp"
#include "sensor/frame_source.hpp"

namespace tofnav::calib {

/// The fit with its in-sample residuals.
struct DistanceFit {
  DistanceCorrection correction;
  int planes = 0;  ///< frames with samples
  std::size_t samples = 0;
  /// RMS over the planes of each plane's mean measured - true radial distance (mm).
  double plane_mean_rms_before_mm = 0, plane_mean_rms_after_mm = 0;
  /// RMS over all samples (noise included).
  double pixel_rms_before_mm = 0, pixel_rms_after_mm = 0;
};

/// Samples of the board in one depth frame: its pose from `detection` (the amplitude image,
/// at least 8 corners) through `camera`, the pixels within the printed squares around the
/// inner corners less half a square. Empty when the board is not found or has no pose.
std::vector<DistanceSample> board_plane_samples(const DepthImage& depth, const Detection& detection,
                                                const Board& board,
                                                const camera::PinholeCamera& camera,
                                                double unit_mm);

/// Fits the correction to the samples of all planes (one vector per frame) and measures the
/// residuals; an error when the fit fails (too few samples, empty range).
Result<DistanceFit> fit_distance_planes(const std::vector<std::vector<DistanceSample>>& planes,
                                        const DistanceFitOptions& options = {});

/// Where the plane of a calibration frame comes from: a board detected in the amplitude image,
/// or the recording's ground truth of the object `truth_object` (its z = 0 plane).
struct DistanceTarget {
  const Board* board = nullptr;
  DetectOptions detect;
  std::string truth_object;
};

/// The samples of every frame of `source` with the target in view (one vector per plane):
/// damaged frames and frames without the target are skipped (reported through `skipped`, if
/// given); `progress(done, total)` after every frame (total = 0 when unknown). An error when a
/// frame lacks what the target needs (an amplitude image, ground truth) or its depth image
/// is not of `camera`'s size.
Result<std::vector<std::vector<DistanceSample>>> distance_planes(
    sensor::FrameSource& source, const DistanceTarget& target, const camera::PinholeCamera& camera,
    double unit_mm, const std::function<void(int done, int total)>& progress = {},
    const std::function<void(const std::string& message)>& skipped = {});

/// The whole procedure: the planes of every source (e.g. sweeps at several distances, so that
/// the fitted range covers the working range), then the fit.
Result<DistanceFit> calibrate_distance(const std::vector<sensor::FrameSource*>& sources,
                                       const DistanceTarget& target,
                                       const camera::PinholeCamera& camera, double unit_mm,
                                       const DistanceFitOptions& options = {});

}  // namespace tofnav::calib
