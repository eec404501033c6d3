// The tracker's stages on simulated frames (src/pose/{prepared_frame,track_frame,track_step,
// detect_step,slide,flip_step}), each run on its own against the frames' truth.
#include <algorithm>
#include <cstdio>
#include <span>

#include <gtest/gtest.h>

#include "pose/detect_step.hpp"
#include "pose/flip_step.hpp"
#include "pose/other_end_search.hpp"
#include "pose/prepared_frame.hpp"
#include "pose/slide.hpp"
#include "pose/track_frame.hpp"
#include "pose/track_step.hpp"
#include "run_scene.hpp"

namespace tofnav::pose {
namespace {

struct Rendered {
  camera::PinholeCamera camera;
  std::vector<camera::OrganizedCloud> clouds;
  std::vector<double> t_ms;
  Eigen::Isometry3d truth;  ///< of the last frame
};

/// The first `frames` lab frames (the impactor held still) of `preset` at `distance`, or the
/// last `last_frames` of them; `systematic`: with the ToF systematic distance error
/// (uncorrected depth).
Rendered lab(const std::string& preset, double distance, bool noise, int frames = 1,
             bool systematic = false, int last_frames = 1 << 30) {
  sim::SceneRequest request;
  request.preset = preset;
  request.distance_mm = distance;
  request.frames = frames;
  request.noise = noise;
  request.color = false;
  sim::RenderOptions options = sim::render_options(request);
  options.systematic_error = systematic;
  auto scene = sim::build_scene(request);
  EXPECT_TRUE(scene.ok()) << scene.error();
  auto source = sim::make_simulated_source(std::move(scene.value()), request.preset, options);
  EXPECT_TRUE(source.ok()) << source.error();
  const sensor::SourceInfo& info = (*source)->info();
  Rendered out;
  out.camera = info.rig.depth;
  const camera::RayTable rays(info.rig.depth);
  for (int k = std::max(0, frames - last_frames); k < frames; ++k) {
    const sensor::Frame f = (*source)->frame(k);
    out.clouds.push_back(camera::backproject(f.depth, rays, info.rig.depth_unit_mm));
    out.t_ms.push_back(f.t_ms);
    out.truth = f.truth->objects.at("impactor").to_camera;
  }
  return out;
}

/// The pose moved `mm` along its symmetry axis.
Eigen::Isometry3d slid(const Eigen::Isometry3d& pose, double mm) {
  Eigen::Isometry3d p = pose;
  p.pretranslate(mm * (pose.linear() * Eigen::Vector3d::UnitZ()));
  return p;
}

TEST(PosePreparedFrame, AQuietFrameIsUsedAsMeasured) {
  const Rendered r = lab("azure-nfov", 700, true);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame f = prepare_frame(r.clouds[0], 0, params, temporal);
  EXPECT_FALSE(f.smoothed);
  EXPECT_EQ(&f.cloud(), &r.clouds[0]);
  EXPECT_EQ(&f.fit_cloud(true), &r.clouds[0]);
  EXPECT_EQ(f.fit_unmoved(true), nullptr);
  EXPECT_EQ(f.noise_scale, 1.0);
  EXPECT_GT(f.raw_noise_mm, 0.0);
  EXPECT_LT(f.raw_noise_mm, params.noisy.above_mm);
}

TEST(PosePreparedFrame, ANoisyFrameIsAveragedUnmixedAndSmoothed) {
  const Rendered r = lab("pmd-224", 1000, true, 2);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame first = prepare_frame(r.clouds[0], r.t_ms[0], params, temporal);
  std::printf("pmd-224 1000 mm: noise %.1f mm, x %.2f left, %d mixed pixels\n", first.raw_noise_mm,
              first.noise_scale, first.mixed_pixels);
  EXPECT_TRUE(first.smoothed);
  EXPECT_GT(first.raw_noise_mm, params.noisy.above_mm);
  EXPECT_LT(first.noise_scale, 1.0);
  EXPECT_GT(first.mixed_pixels, 0);
  EXPECT_NE(&first.cloud(), &r.clouds[0]);
  const PreparedFrame second = prepare_frame(r.clouds[1], r.t_ms[1], params, temporal);
  ASSERT_FALSE(second.averaged.points.empty());
  EXPECT_EQ(&second.fit_cloud(true), &second.averaged);
  EXPECT_EQ(second.fit_unmoved(true), &second.unmoved);
  EXPECT_EQ(&second.fit_cloud(false), second.raw);
}

TEST(PoseTrackStep, TracksFromTheTruthAndReportsWhatItCannot) {
  const Rendered r = lab("azure-nfov", 700, false);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(r.clouds[0], 0, params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const auto model = test::impactor_model();
  const TrackFrame frame(*model, r.camera, prepared, effective);
  const std::vector<Eigen::Isometry3d> from_truth{slid(r.truth, 5)};
  const std::optional<Reported> tracked = track_from_predictions(frame, from_truth, false);
  ASSERT_TRUE(tracked);
  EXPECT_EQ(tracked->status, TrackStatus::tracking);
  const PoseError e = pose_error(tracked->pose.icp.model_to_camera, r.truth);
  EXPECT_LT(e.axis_deg, 1.0);
  EXPECT_LT(e.centre_mm, 2.0);
  // A prediction in the air beside the instrument: nothing to track, reported when asked.
  Eigen::Isometry3d air = r.truth;
  air.pretranslate(Eigen::Vector3d(0, -400, 0));
  const std::vector<Eigen::Isometry3d> from_air{air};
  EXPECT_FALSE(track_from_predictions(frame, from_air, false));
  const std::optional<Reported> reported = track_from_predictions(frame, from_air, true);
  ASSERT_TRUE(reported);
  EXPECT_EQ(reported->status, TrackStatus::unverified);
  EXPECT_NE(reported->rejection, Rejection::none);
}

TEST(PoseDetectStep, FindsTheImpactorAndCountsItsDetections) {
  const Rendered r = lab("azure-nfov", 700, false);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(r.clouds[0], 0, params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const auto model = test::impactor_model();
  const TrackFrame frame(*model, r.camera, prepared, effective);
  std::uint64_t detections = 0;
  const DetectOutcome d = detect_pose(frame, FrameHints{}, detections, false, false, false);
  ASSERT_TRUE(d.report);
  EXPECT_EQ(d.report->status, TrackStatus::tracking);
  EXPECT_GE(detections, 1u);
  const PoseError e = pose_error(d.report->pose.icp.model_to_camera, r.truth);
  EXPECT_LT(e.axis_deg, 2.0);
  EXPECT_LT(e.centre_mm, 3.0);
  EXPECT_TRUE(d.tentative.empty());  // not confirming
}

TEST(PoseDetectStep, SearchesLongerSoonAfterAVerifiedPose) {
  // A flat wall where the impactor was: nothing to find, so every round runs.
  Rendered r = lab("azure-nfov", 700, false);
  for (Eigen::Vector3f& p : r.clouds[0].points) {
    if (camera::OrganizedCloud::valid(p)) p *= 700.0f / p.z();
  }
  const TrackerParams params;
  ASSERT_GT(params.recent_detection_rounds, params.detection_rounds);
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(r.clouds[0], 0, params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const auto model = test::impactor_model();
  const TrackFrame frame(*model, r.camera, prepared, effective);
  std::uint64_t cold = 0, recent = 0;
  const auto found = [](const DetectOutcome& d) {
    return d.report && d.report->status == TrackStatus::tracking;
  };
  EXPECT_FALSE(found(detect_pose(frame, FrameHints{}, cold, false, false, false)));
  EXPECT_FALSE(found(detect_pose(frame, FrameHints{}, recent, false, false, true)));
  EXPECT_EQ(cold, std::uint64_t(params.detection_rounds));
  EXPECT_EQ(recent, std::uint64_t(params.recent_detection_rounds));
}

TEST(PoseFlipStep, TakesADetectionOverARivalThatDoesNotVerify) {
  // Lab 400 mm, uncorrected depth, frame 100: the cup seen nearly end on. A candidate of the
  // detection explains more of the pixels than the true pose (turn ratio >= switch_ratio) but
  // does not verify and ranks far below it: the true pose is taken, not refused.
  const Rendered r = lab("azure-nfov", 400, true, 101, true, 1);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(r.clouds.back(), r.t_ms.back(), params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const auto model = test::impactor_model();
  const TrackFrame frame(*model, r.camera, prepared, effective);
  std::uint64_t detections = 0;
  DetectOutcome d = detect_pose(frame, FrameHints{}, detections, false, false, false);
  ASSERT_TRUE(d.report);
  ASSERT_EQ(d.report->status, TrackStatus::tracking);
  const std::span<const Eigen::Isometry3d> alternatives(
      d.opposite.data(), std::min<std::size_t>(d.opposite.size(), 7));
  const FlipOutcome flip = check_end_over_end(frame, d.report->pose, true, alternatives);
  ASSERT_TRUE(flip.ratio);
  std::printf("turn ratio %.2f, %zu alternatives\n", *flip.ratio, alternatives.size());
  EXPECT_GE(*flip.ratio, params.flip.switch_ratio);  // the case this test is about
  EXPECT_FALSE(flip.turned);
  EXPECT_EQ(flip.rejection, Rejection::none);
  const PoseError e = pose_error(d.report->pose.icp.model_to_camera, r.truth);
  EXPECT_LT(e.axis_deg, 1.5);
  EXPECT_LT(e.centre_mm, 4.0);  // the uncorrected depth puts it about 3 mm behind
}

TEST(PoseFlipStep, KeepsTheTrueEndAndDropsATrackedTurn) {
  const Rendered r = lab("azure-nfov", 700, false);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(r.clouds[0], 0, params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const auto model = test::impactor_model();
  const TrackFrame frame(*model, r.camera, prepared, effective);
  const PoseCandidate truth = frame.verified(frame.refine(r.truth));
  const FlipOutcome kept = check_end_over_end(frame, truth, false, {});
  ASSERT_TRUE(kept.ratio);
  std::printf("turn ratio at the truth %.2f\n", *kept.ratio);
  EXPECT_LT(*kept.ratio, params.flip.max_tracked_ratio);
  EXPECT_EQ(kept.rejection, Rejection::none);
  // The pose turned end over end about its centre, as if tracking had followed the wrong end.
  Eigen::Isometry3d turned = r.truth * Eigen::Translation3d(model->centre) *
                             Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                             Eigen::Translation3d(-model->centre);
  const PoseCandidate wrong = frame.verified(frame.refine(turned));
  const FlipOutcome dropped = check_end_over_end(frame, wrong, false, {});
  EXPECT_NE(dropped.rejection, Rejection::none);
  EXPECT_EQ(dropped.wrong_end_tracked, dropped.rejection == Rejection::flip);
}

TEST(PoseOtherEndSearch, FindsOnlyPosesWithTheOtherEnd) {
  const Rendered r = lab("azure-nfov", 700, false);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(r.clouds[0], 0, params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const auto model = test::impactor_model();
  const TrackFrame frame(*model, r.camera, prepared, effective);
  const Eigen::Vector3d axis = r.truth.linear() * model->symmetry_axis;
  std::uint64_t detections = 0;
  const std::vector<Eigen::Isometry3d> others = search_other_end(frame, r.truth, axis, detections);
  std::printf("other end: %zu candidates\n", others.size());
  EXPECT_EQ(detections, 1u);
  EXPECT_LE(others.size(), 3u);
  for (const Eigen::Isometry3d& pose : others) {
    EXPECT_TRUE(other_end(*model, pose, axis));
  }
  // Searched from the turned pose, the true end is among what it finds.
  const std::vector<Eigen::Isometry3d> back = search_other_end(frame, r.truth, -axis, detections);
  EXPECT_EQ(detections, 2u);
  ASSERT_FALSE(back.empty());
  EXPECT_LT(pose_error(back.front(), r.truth).axis_deg, 5.0);
}

TEST(PoseSlide, PutsAPoseSlidAlongItsAxisBack) {
  // Frame 40: the cup axis 45 deg from the line of sight (a search across it has room).
  const Rendered r = lab("azure-nfov", 700, false, 41);
  const TrackerParams params;
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(r.clouds.back(), 0, params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const auto model = test::impactor_model();
  const TrackFrame frame(*model, r.camera, prepared, effective);
  // Slid 20 mm along the image-plane part of its axis (where the search looks; the depth is
  // ICP's to fit).
  const Eigen::Vector3d axis = r.truth.linear() * model->symmetry_axis;
  const Eigen::Vector3d sight = (r.truth * model->centre).normalized();
  IcpResult off;
  off.model_to_camera = r.truth;
  off.model_to_camera.pretranslate(20 * (axis - axis.dot(sight) * sight).normalized());
  off.inliers = 100;
  off.rms_mm = 1;
  const PoseCandidate start{off, frame.verify(off), false};
  const std::optional<PoseCandidate> moved = slide(frame, start, false);
  ASSERT_TRUE(moved);
  EXPECT_TRUE(moved->slid);
  const double before = pose_error(off.model_to_camera, r.truth).centre_mm;
  const double after = pose_error(moved->icp.model_to_camera, r.truth).centre_mm;
  std::printf("slide search: centre %.1f -> %.1f mm\n", before, after);
  EXPECT_LT(after, 0.5 * before);
  EXPECT_GT(moved->verification.rank(), start.verification.rank());
}

}  // namespace
}  // namespace tofnav::pose
