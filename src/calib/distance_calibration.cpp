#include "calib/distance_calibration.hpp"

#include <algorithm>
#include <cmath>

#include "calib/intrinsics.hpp"

namespace tofnav::calib {
namespace {

double rms(double sum_squares, std::size_t n) {
  return n > 0 ? std::sqrt(sum_squares / static_cast<double>(n)) : 0.0;
}

}  // namespace

std::vector<DistanceSample> board_plane_samples(const DepthImage& depth, const Detection& detection,
                                                const Board& board,
                                                const camera::PinholeCamera& camera,
                                                double unit_mm) {
  if (detection.ids.size() < 8) return {};
  auto pose = board_pose(detection, board, camera);
  if (!pose) return {};
  const double s = board.square_mm;
  const Eigen::AlignedBox2d extent(
      Eigen::Vector2d(-0.5 * s, -0.5 * s),
      Eigen::Vector2d((board.corners_x() - 0.5) * s, (board.corners_y() - 0.5) * s));
  return plane_samples(depth, camera, unit_mm, *pose, 1, extent);
}

Result<DistanceFit> fit_distance_planes(const std::vector<std::vector<DistanceSample>>& planes,
                                        const DistanceFitOptions& options) {
  std::vector<DistanceSample> all;
  for (const auto& v : planes) all.insert(all.end(), v.begin(), v.end());
  auto correction = fit_distance_correction(all, options);
  if (!correction) return correction.take_error();
  DistanceFit out;
  out.correction = std::move(*correction);
  out.samples = all.size();
  double mean_b2 = 0, mean_a2 = 0, px_b2 = 0, px_a2 = 0;
  for (const auto& v : planes) {
    if (v.empty()) continue;
    double sb = 0, sa = 0;
    for (const DistanceSample& s : v) {
      const double b = s.measured_mm - s.true_mm;
      const double a = out.correction.corrected_mm(s.measured_mm) - s.true_mm;
      sb += b, sa += a;
      px_b2 += b * b, px_a2 += a * a;
    }
    const double n = static_cast<double>(v.size());
    mean_b2 += (sb / n) * (sb / n);
    mean_a2 += (sa / n) * (sa / n);
    ++out.planes;
  }
  const auto planes_n = static_cast<std::size_t>(out.planes);
  out.plane_mean_rms_before_mm = rms(mean_b2, planes_n);
  out.plane_mean_rms_after_mm = rms(mean_a2, planes_n);
  out.pixel_rms_before_mm = rms(px_b2, all.size());
  out.pixel_rms_after_mm = rms(px_a2, all.size());
  return out;
}

Result<std::vector<std::vector<DistanceSample>>> distance_planes(
    sensor::FrameSource& source, const DistanceTarget& target, const camera::PinholeCamera& camera,
    double unit_mm, const std::function<void(int done, int total)>& progress,
    const std::function<void(const std::string& message)>& skipped) {
  if ((target.board == nullptr) == target.truth_object.empty()) {
    return fail("calibrate distance: give either a board or a ground-truth object");
  }
  const int total = source.info().frame_count.value_or(0);
  std::vector<std::vector<DistanceSample>> planes;
  int done = 0;
  while (auto next = source.next()) {
    ++done;
    if (!next->ok()) {
      if (skipped) skipped(next->error());
    } else {
      const sensor::Frame& f = next->value();
      const std::string name = "frame " + std::to_string(f.index);
      if (f.depth.width != camera.width || f.depth.height != camera.height) {
        return fail(name + ": depth image " + std::to_string(f.depth.width) + "x" +
                    std::to_string(f.depth.height) + ", the depth camera is " +
                    std::to_string(camera.width) + "x" + std::to_string(camera.height));
      }
      std::vector<DistanceSample> samples;
      if (target.board) {
        if (f.amplitude.empty()) return fail(name + " has no amplitude image");
        const Detection det =
            detect_board(normalize_amplitude(f.amplitude), *target.board, target.detect);
        samples = board_plane_samples(f.depth, det, *target.board, camera, unit_mm);
        if (samples.empty() && skipped) skipped(name + ": no board pose");
      } else {
        if (!f.truth) return fail(name + " has no ground truth");
        const auto it = f.truth->objects.find(target.truth_object);
        if (it != f.truth->objects.end()) {
          samples = plane_samples(f.depth, camera, unit_mm, it->second.to_camera);
        } else if (skipped) {
          skipped(name + ": no " + target.truth_object + " in the ground truth");
        }
      }
      if (!samples.empty()) planes.push_back(std::move(samples));
    }
    if (progress) progress(done, std::max(total, done));
  }
  return planes;
}

Result<DistanceFit> calibrate_distance(const std::vector<sensor::FrameSource*>& sources,
                                       const DistanceTarget& target,
                                       const camera::PinholeCamera& camera, double unit_mm,
                                       const DistanceFitOptions& options) {
  std::vector<std::vector<DistanceSample>> planes;
  for (sensor::FrameSource* source : sources) {
    if (source == nullptr) return fail("calibrate distance: no source");
    auto p = distance_planes(*source, target, camera, unit_mm);
    if (!p) return fail(source->info().description + ": " + p.error());
    for (auto& v : *p) planes.push_back(std::move(v));
  }
  if (planes.empty()) return fail("calibrate distance: no frame with a plane of known pose");
  return fit_distance_planes(planes, options);
}

}  // namespace tofnav::calib
