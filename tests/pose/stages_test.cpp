// The tracker's stages on their own (src/pose/{rejection,noise_profile,acceptance,motion,
// confirmation}): each against figures worked out by hand.
#include <cmath>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "pose/acceptance.hpp"
#include "pose/confirmation.hpp"
#include "pose/motion.hpp"
#include "pose/noise_profile.hpp"
#include "pose/rejection.hpp"
#include "pose/track_frame.hpp"
#include "pose/tracker_params.hpp"
#include "synthetic.hpp"

namespace tofnav::pose {
namespace {

TEST(PoseRejection, EveryReasonHasItsOwnTextAndNoneHasNone) {
  std::set<std::string> seen;
  for (int r = static_cast<int>(Rejection::in_view); r <= static_cast<int>(Rejection::track_step);
       ++r) {
    const std::string text(to_string(static_cast<Rejection>(r)));
    EXPECT_FALSE(text.empty()) << r;
    EXPECT_TRUE(seen.insert(text).second) << text;
  }
  EXPECT_EQ(to_string(Rejection::none), "");
  // The texts `tofnav track` has always written.
  EXPECT_EQ(to_string(Rejection::raw_violation), "raw violation");
  EXPECT_EQ(to_string(Rejection::no_flip_evidence), "no flip evidence");
  EXPECT_EQ(to_string(Rejection::track_step), "track step");
}

/// A plane at `z` mm with Gaussian depth noise `sigma` mm on the left half, and one at `far_z`
/// with `far_sigma` on the right.
camera::OrganizedCloud noisy_planes(double z, double sigma, double far_z, double far_sigma) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  return test::on_unit_rays(200, 200, [&](int x, int) {
    return x < 100 ? z + sigma * n(rng) : far_z + far_sigma * n(rng);
  });
}

TEST(PoseNoiseProfile, MeasuresTheNoiseOfEachDepthOnItsOwn) {
  const NoiseProfile profile(noisy_planes(750, 4.0, 2550, 20.0));
  EXPECT_NEAR(profile.at(750), 4.0, 0.6);
  EXPECT_NEAR(profile.at(2550), 20.0, 3.0);
  // The working volume's noise is the near plane's: the far wall does not set it.
  EXPECT_NEAR(profile.within(1600), 4.0, 0.6);
  // A depth without samples takes the nearest bins that have them.
  EXPECT_NEAR(profile.at(950), 4.0, 0.6);
}

TEST(PoseNoiseProfile, AFlatNoiseFreeFrameHasNone) {
  const NoiseProfile profile(test::on_unit_rays(100, 100, [](int, int) { return 800.0; }));
  EXPECT_EQ(profile.within(1600), 0.0);
  EXPECT_EQ(profile.at(800), 0.0);
}

/// A verification that passes every test of the default TrackerParams, for `model` with 100
/// verification points, 20 of them in the anchor.
Verification passing() {
  Verification v;
  v.in_view = v.facing = 80;
  v.support_share = 0.9;
  v.violation_share = 0.01;
  v.raw_violation_share = 0.0;
  v.contour_share = 0.9;
  v.contour = 20;
  v.normal_spread = 0.3;
  v.misaligned_share = 0.05;
  v.score = 0.95;
  v.anchor_in_view = v.anchor_facing = 20;
  v.anchor_score = 0.9;
  v.anchor_supported = 15;
  return v;
}

Model judged_model() {
  Model m;
  m.points.resize(100);
  m.verify_points.resize(100);
  m.anchor_verify_points = 20;
  m.centre = Eigen::Vector3d(0, 0, 0);
  return m;
}

IcpResult fitted(double z = 700) {
  IcpResult icp;
  icp.model_to_camera.translation() = Eigen::Vector3d(0, 0, z);
  icp.inliers = 100;
  icp.rms_mm = 1.0;
  return icp;
}

TEST(PoseJudge, NamesTheFirstTestAPoseFails) {
  const Model model = judged_model();
  const TrackerParams params;
  const PoseJudge judge(model, params, acceptance_figures(params, false));
  EXPECT_EQ(judge(fitted(), passing(), PoseOrigin::detected), Rejection::none);
  const auto failing = [&](auto change) {
    Verification v = passing();
    IcpResult icp = fitted();
    change(v, icp);
    return judge(icp, v, PoseOrigin::detected);
  };
  EXPECT_EQ(failing([](Verification& v, IcpResult&) { v.in_view = 10; }), Rejection::in_view);
  EXPECT_EQ(failing([](Verification&, IcpResult& i) { i.inliers = 5; }), Rejection::inliers);
  EXPECT_EQ(failing([](Verification& v, IcpResult&) { v.violation_share = 0.1; }),
            Rejection::violation);
  EXPECT_EQ(failing([](Verification& v, IcpResult&) { v.raw_violation_share = 0.1; }),
            Rejection::raw_violation);
  EXPECT_EQ(failing([](Verification& v, IcpResult&) { v.contour = 1; }), Rejection::contour_points);
  EXPECT_EQ(
      failing([](Verification&, IcpResult& i) { i.model_to_camera.translation().z() = 2000; }),
      Rejection::depth);
  EXPECT_EQ(failing([](Verification&, IcpResult& i) { i.rms_mm = 5; }), Rejection::rms);
  EXPECT_EQ(failing([](Verification& v, IcpResult&) { v.score = 0.6; }), Rejection::score);
  EXPECT_EQ(failing([](Verification& v, IcpResult&) { v.anchor_score = 0.5; }), Rejection::anchor);
  // In order: the shape's tests before the score.
  EXPECT_EQ(failing([](Verification& v, IcpResult& i) {
              v.score = 0.1;
              i.rms_mm = 9;
            }),
            Rejection::rms);
}

TEST(PoseJudge, NoisyFramesJudgeDetectionsStricterThanTrackedPoses) {
  const Model model = judged_model();
  const TrackerParams params;
  const PoseJudge quiet(model, params, acceptance_figures(params, false)),
      noisy(model, params, acceptance_figures(params, true));
  Verification v = passing();
  v.score = 0.8;  // enough at min_score, short of min_score_smoothed
  EXPECT_EQ(quiet(fitted(), v, PoseOrigin::detected), Rejection::none);
  EXPECT_EQ(noisy(fitted(), v, PoseOrigin::detected), Rejection::score);
  v = passing();
  v.anchor_score = 0.7;  // between min_anchor_score_smoothed and min_anchor_score
  EXPECT_EQ(noisy(fitted(), v, PoseOrigin::tracked), Rejection::none);
  EXPECT_EQ(noisy(fitted(), v, PoseOrigin::detected), Rejection::anchor);
  EXPECT_EQ(quiet(fitted(), v, PoseOrigin::tracked), Rejection::anchor);
}

TEST(PoseJudge, AHiddenAnchorNeedsTheRestToAgreeAllTheBetter) {
  const Model model = judged_model();
  const TrackerParams params;
  const PoseJudge judge(model, params, acceptance_figures(params, false));
  Verification v = passing();
  v.anchor_score = 0;
  v.anchor_supported = 0;
  v.anchor_occluded = 18;  // behind a hand
  EXPECT_TRUE(judge.anchor_ok(v, PoseOrigin::detected));
  v.score = 0.85;  // below hidden_anchor_min_score
  EXPECT_FALSE(judge.anchor_ok(v, PoseOrigin::detected));
}

TEST(PoseJudge, ATentativePoseMayFallShortOfTheScoreButNotOfTheShape) {
  const Model model = judged_model();
  const TrackerParams params;
  const PoseJudge judge(model, params, acceptance_figures(params, true));
  Verification v = passing();
  v.score = 0.82;
  v.anchor_score = 0.4;
  v.anchor_supported = 2;
  EXPECT_NE(judge(fitted(), v, PoseOrigin::detected), Rejection::none);
  EXPECT_TRUE(judge.tentative(fitted(), v));
  v.violation_share = 0.2;
  EXPECT_FALSE(judge.tentative(fitted(), v));
}

Eigen::Isometry3d at(double x, double angle_deg = 0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() =
      Eigen::AngleAxisd(angle_deg * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, 0, 700);
  return p;
}

TEST(PoseMotion, ExtrapolatesAtConstantVelocityAfterTwoTrackedFrames) {
  Model model = judged_model();
  model.centre = Eigen::Vector3d(0, 0, 50);
  MotionMemory motion;
  EXPECT_TRUE(motion.predictions(model, 0, std::nullopt).empty());
  motion.remember(at(0, 0), 0, true);
  ASSERT_EQ(motion.predictions(model, 33, std::nullopt).size(), 1u);  // the last pose alone
  motion.remember(at(10, 2), 33, false);
  const auto p = motion.predictions(model, 66, at(99));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0].translation().x(), 99, 1e-9);  // the hint first
  // One step on: the centre moved as much again, turned 2 deg further about x.
  const Eigen::Vector3d c0 = at(0, 0) * model.centre, c1 = at(10, 2) * model.centre;
  EXPECT_LT((p[1] * model.centre - (2 * c1 - c0)).norm(), 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(p[1].linear()).angle(), 4 * M_PI / 180, 1e-9);
  EXPECT_NEAR(p[2].translation().x(), 10, 1e-9);
  // Three intervals at most.
  const auto far = motion.predictions(model, 33 + 10 * 33, std::nullopt);
  EXPECT_LT((far[0] * model.centre - (4 * c1 - 3 * c0)).norm(), 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(far[0].linear()).angle(), 8 * M_PI / 180, 1e-9);
  // A detection starts the velocity over; a gap drops it.
  motion.remember(at(50), 99, true);
  EXPECT_EQ(motion.predictions(model, 132, std::nullopt).size(), 1u);
  motion.forget();
  EXPECT_TRUE(motion.predictions(model, 165, std::nullopt).empty());
}

TEST(PoseConfirmation, SamePoseIsTheEvaluationsCriterionAboutTheCentre) {
  const Model model = judged_model();
  const TrackerParams params;  // confirm_mm 10, confirm_deg 5
  EXPECT_TRUE(same_pose(model, params, at(0), at(9)));
  EXPECT_FALSE(same_pose(model, params, at(0), at(11)));
  EXPECT_TRUE(same_pose(model, params, at(0, 0), at(0, 4)));
  EXPECT_FALSE(same_pose(model, params, at(0, 0), at(0, 6)));
}

TEST(PoseConfirmation, ChainsCountConsecutiveFramesNearEachOther) {
  const Model model = judged_model();
  const TrackerParams params;  // confirm: 3 frames, within 10 mm and 5 deg
  const camera::OrganizedCloud cloud = test::on_unit_rays(8, 8, [](int, int) { return 700.0; });
  TemporalDepthFilter temporal(params.noisy.temporal);
  const PreparedFrame prepared = prepare_frame(cloud, 0, params, temporal);
  const FrameParams effective = frame_params(params, prepared);
  const camera::PinholeCamera camera = camera::PinholeCamera::from_fov(8, 8, 60.0, 60.0);
  const TrackFrame frame(model, camera, prepared, effective);
  const auto candidate = [](const Eigen::Isometry3d& pose) {
    IcpResult icp;
    icp.model_to_camera = pose;
    return icp;
  };
  Confirmation confirmation;
  // Two candidates of one pose merge into one chain; another pose starts its own.
  std::vector<IcpResult> first{candidate(at(0)), candidate(at(3)), candidate(at(50))};
  std::vector<Confirmation::Chain> chains = confirmation.chain(frame, first);
  ASSERT_EQ(chains.size(), 2u);
  EXPECT_EQ(chains[0].frames, 1);
  EXPECT_EQ(chains[1].frames, 1);
  confirmation.remember(chains, std::nullopt, params.noisy.confirm.frames);
  const std::vector<IcpResult> second{candidate(at(5)), candidate(at(120))};
  chains = confirmation.chain(frame, second);
  ASSERT_EQ(chains.size(), 2u);
  EXPECT_EQ(chains[0].frames, 2);  // near the first frame's pose at 0 / 3 mm
  EXPECT_EQ(chains[1].frames, 1);  // nothing near it before
  // A verified pose counts as confirmed for the next frame.
  confirmation.remember({}, at(200), params.noisy.confirm.frames);
  const std::vector<IcpResult> third{candidate(at(204))};
  chains = confirmation.chain(frame, third);
  ASSERT_EQ(chains.size(), 1u);
  EXPECT_EQ(chains[0].frames, params.noisy.confirm.frames + 1);
  confirmation.clear();
  EXPECT_EQ(confirmation.chain(frame, third)[0].frames, 1);
}

}  // namespace
}  // namespace tofnav::pose
