// Acceptance of the instrument tracker on the simulator's scenes (issue 4), in-process:
//   lab, azure-nfov, 400/700/1000 mm, 200 frames each: recognition >= 99 %, no false pose,
//     axis RMS <= 0.5 deg, max <= 1.5 deg, cup-centre RMS <= 2 mm;
//   lab, pmd-224: axis RMS <= 1.5 deg at 400 and 700 mm, <= 2.5 deg at 1000 mm,
//     recognition >= 97 %;
//   occlusion 30 %: recognition >= 98 %, false poses <= 0.5 %;
//   handheld: recognition >= 97 %.
// The same lab scenes through the ToF distance correction (issue 7): the preset calibrated as
// a user would (docs/calibration.md) -- the simulator's `calibration` scene in a near and a
// far sweep, the board found in the amplitude image, calib::calibrate_distance -- and the lab
// scene's source wrapped in calib::with_calibration. LabAzureCorrected has LabAzure's figures;
// LabPmd224Corrected has issue 4's pmd-224 figures at each distance, and at 1000 mm prints the
// run without the correction too and requires the correction to lower the axis error (issue
// 7's last item). The uncorrected LabAzure 400 mm and LabPmd224 400/700 mm fail on the
// simulated systematic distance error (docs/calibration.md).
// Under the sanitizers a tenth of the frames. Diagnostic runs (one distance, another seed or
// sensor, per-frame output) change the request and the parameters here, in code.
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/calibrated_source.hpp"
#include "calib/distance_calibration.hpp"
#include "run_scene.hpp"
#include "support/distance_calibration.hpp"

namespace tofnav::pose {
namespace {

int frames_for(int normal) {
#ifdef TOFNAV_SANITIZED
  return std::max(10, normal / 10);
#else
  return normal;
#endif
}

std::vector<double> distances() {
  return {400.0, 700.0, 1000.0};
}

// Issue 4's lab azure-nfov figures.
void expect_lab_azure_figures(const EvaluationReport& r, double distance) {
  EXPECT_GE(r.recognition_rate, 0.99) << distance;
  EXPECT_EQ(r.false_poses, 0) << distance;
  EXPECT_LE(r.axis_error_deg.rms, 0.5) << distance;
  EXPECT_LE(r.axis_error_deg.max, 1.5) << distance;
  EXPECT_LE(r.position_error_mm.rms, 2.0) << distance;
}

TEST(PoseAcceptance, LabAzure) {
  for (double distance : distances()) {
    sim::SceneRequest request;
    request.distance_mm = distance;
    request.frames = frames_for(200);
    const EvaluationReport r = test::run_scene(request);
    test::print_report("lab azure-nfov " + std::to_string(int(distance)), r);
    expect_lab_azure_figures(r, distance);
  }
}

TEST(PoseAcceptance, LabPmd224) {
  for (double distance : distances()) {
    sim::SceneRequest request;
    request.preset = "pmd-224";
    request.distance_mm = distance;
    request.frames = frames_for(100);
    const EvaluationReport r = test::run_scene(request);
    test::print_report("lab pmd-224 " + std::to_string(int(distance)), r);
    EXPECT_GE(r.recognition_rate, 0.97) << distance;
    EXPECT_LE(r.axis_error_deg.rms, distance > 850 ? 2.5 : 1.5) << distance;
  }
}

// The distance calibration of `preset`, once per process: two sweeps of the `calibration`
// scene (board at 0.6-1.5 x 420 mm and x 800 mm: radial 270..1260 mm, the lab scenes' range),
// the board pose from the amplitude image (the preset's intrinsics), the fit.
const calib::DistanceFit& distance_calibration(const std::string& preset) {
  static std::map<std::string, calib::DistanceFit> cache;
  if (auto it = cache.find(preset); it != cache.end()) return it->second;
#ifdef TOFNAV_SANITIZED
  const int frames = 10;
#else
  const int frames = 30;
#endif
  calib::DistanceFit fit = tofnav::test::simulated_distance_calibration(
      preset, frames, [](const sim::SceneRequest& r) { return test::scene_source(r); });
  std::printf(
      "[calib] %s: %d planes, %zu samples, %.0f..%.0f mm; per-plane mean error RMS %.3f -> "
      "%.3f mm, per-pixel RMS %.3f -> %.3f mm (in-sample)\n",
      preset.c_str(), fit.planes, fit.samples, fit.correction.min_mm(), fit.correction.max_mm(),
      fit.plane_mean_rms_before_mm, fit.plane_mean_rms_after_mm, fit.pixel_rms_before_mm,
      fit.pixel_rms_after_mm);
  return cache.emplace(preset, std::move(fit)).first->second;
}

// The lab scene of `request` through the preset's distance correction.
EvaluationReport run_corrected(const sim::SceneRequest& request) {
  std::unique_ptr<sensor::FrameSource> source = test::scene_source(request);
  calib::RigCalibration calibration;
  calibration.rig = source->info().rig;  // the distance correction only; intrinsics as simulated
  calibration.distance = distance_calibration(request.preset).correction;
  auto corrected = calib::with_calibration(std::move(source), std::move(calibration));
  if (!corrected.ok()) throw std::runtime_error(corrected.error());
  return test::run_source(**corrected);
}

TEST(PoseAcceptance, LabAzureCorrected) {
  for (double distance : distances()) {
    sim::SceneRequest request;
    request.distance_mm = distance;
    request.frames = frames_for(200);
    const EvaluationReport r = run_corrected(request);
    test::print_report("lab azure-nfov " + std::to_string(int(distance)) + " corrected", r);
    expect_lab_azure_figures(r, distance);
  }
}

TEST(PoseAcceptance, LabPmd224Corrected) {
  // Issue 4's pmd-224 figures at each distance; at 1000 mm issue 7's comparison with the
  // uncorrected depth too.
  for (double distance : distances()) {
    sim::SceneRequest request;
    request.preset = "pmd-224";
    request.distance_mm = distance;
    request.frames = frames_for(100);
    const EvaluationReport corrected = run_corrected(request);
    const std::string name = "lab pmd-224 " + std::to_string(int(distance));
    test::print_report(name + " corrected", corrected);
    EXPECT_GE(corrected.recognition_rate, 0.97) << distance;
    EXPECT_LE(corrected.axis_error_deg.rms, distance > 850 ? 2.5 : 1.5) << distance;
    if (distance < 1000) continue;
    const EvaluationReport raw = test::run_scene(request);
    test::print_report(name, raw);
    if (raw.verified == 0 || corrected.verified == 0) {
      ADD_FAILURE() << name << ": verified poses without correction " << raw.verified << ", with "
                    << corrected.verified << " of " << raw.frames
                    << ": the axis errors cannot be compared (issue 7)";
    } else {
      EXPECT_LT(corrected.axis_error_deg.rms, raw.axis_error_deg.rms)
          << "issue 7: the correction lowers the axis error";
    }
  }
}

/// The sensor of the occlusion and handheld scenes (their acceptance is azure-nfov's).
std::string scene_preset() {
  return "azure-nfov";
}

TEST(PoseAcceptance, Occlusion30) {
  sim::SceneRequest request;
  request.preset = scene_preset();
  request.scene = "occlusion";
  request.occlusion = 0.3;
  request.frames = frames_for(100);
  const EvaluationReport r = test::run_scene(request);
  test::print_report("occlusion 30 % " + request.preset + " 700", r);
  EXPECT_GE(r.recognition_rate, 0.98);
  EXPECT_LE(r.false_pose_rate, 0.005);
}

TEST(PoseAcceptance, Occlusion30Corrected) {
  // Issue 4's "errors within 1.5 x the unoccluded figures", both through the distance
  // correction: the occlusion scene is the lab scene at 700 mm with a hand moving in front,
  // compared here with the same lab frames without the hand.
  sim::SceneRequest request;
  request.preset = scene_preset();
  request.distance_mm = 700;
  request.frames = frames_for(100);
  const EvaluationReport clear = run_corrected(request);
  request.scene = "occlusion";
  request.occlusion = 0.3;
  const EvaluationReport r = run_corrected(request);
  test::print_report("lab " + request.preset + " 700 corrected", clear);
  test::print_report("occlusion 30 % " + request.preset + " 700 corrected", r);
  EXPECT_GE(r.recognition_rate, 0.98);
  EXPECT_LE(r.false_pose_rate, 0.005);
  EXPECT_LE(r.axis_error_deg.rms, 1.5 * clear.axis_error_deg.rms);
  EXPECT_LE(r.position_error_mm.rms, 1.5 * clear.position_error_mm.rms);
}

TEST(PoseAcceptance, Handheld) {
  sim::SceneRequest request;
  request.preset = scene_preset();
  request.scene = "handheld";
  request.frames = frames_for(100);
  const EvaluationReport r = test::run_scene(request);
  test::print_report("handheld " + request.preset, r);
  EXPECT_GE(r.recognition_rate, 0.97);
}

}  // namespace
}  // namespace tofnav::pose
