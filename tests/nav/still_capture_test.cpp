#include "nav/still_capture.hpp"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace tofnav::nav {
namespace {

constexpr double kPeriodMs = 1000.0 / 30.0;

struct Stream {
  std::mt19937_64 rng{11};
  std::vector<TipSample> samples;
  double t = 0.0;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();

  void still(const Eigen::Vector3d& at, double ms, double noise = 0.15) {
    std::normal_distribution<double> g(0, noise);
    tip = at;
    for (double end = t + ms; t < end; t += kPeriodMs) {
      samples.push_back({t, at + Eigen::Vector3d(g(rng), g(rng), g(rng)), TrackStatus::tracking});
    }
  }
  void move_to(const Eigen::Vector3d& to, double ms) {
    const Eigen::Vector3d from = tip;
    const double start = t;
    for (double end = t + ms; t < end; t += kPeriodMs) {
      const double s = (t - start) / ms;
      samples.push_back({t, from + s * (to - from), TrackStatus::tracking});
    }
    tip = to;
  }
  void drift(const Eigen::Vector3d& by, double ms) { move_to(tip + by, ms); }
  void lost(double ms) {
    for (double end = t + ms; t < end; t += kPeriodMs) {
      samples.push_back({t, tip, TrackStatus::lost});
    }
  }
};

TEST(Stillness, MeanOfTheStillPeriodIsTheLandmark) {
  Stream s;
  s.tip = {0, 0, 0};
  s.move_to({100, 50, 20}, 800);
  const double still_start = s.t;
  s.still({100, 50, 20}, 1600);
  const Result<StillPeriod> p = find_still_period(s.samples);
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_LT((p->point - Eigen::Vector3d(100, 50, 20)).norm(), 0.15);
  EXPECT_GE(p->duration_ms(), 1000.0);
  EXPECT_GE(p->t_start_ms, still_start - 2 * kPeriodMs);
  EXPECT_LE(p->spread, 1.0);
  EXPECT_GT(p->rms, 0.1);
  EXPECT_LT(p->rms, 0.4);
}

TEST(Stillness, APointerThatKeepsMovingIsRejectedWithTheSpread) {
  Stream s;
  s.tip = {0, 0, 0};
  s.drift({8, 0, 0}, 3000);  // 2.7 mm/s: never within 1 mm of the mean for a whole second
  const Result<StillPeriod> p = find_still_period(s.samples);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("pointer moved"), std::string::npos) << p.error();
}

TEST(Stillness, TrackingGapsRestartTheWindow) {
  Stream s;
  s.still({1, 2, 3}, 700);
  s.lost(100);
  s.still({1, 2, 3}, 700);
  Result<StillPeriod> p = find_still_period(s.samples);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("at most"), std::string::npos) << p.error();
  s.still({1, 2, 3}, 400);  // now 1.1 s uninterrupted
  p = find_still_period(s.samples);
  EXPECT_TRUE(p.ok()) << p.error();

  Stream mostly_lost;
  mostly_lost.lost(2000);
  mostly_lost.still({0, 0, 0}, 300);
  p = find_still_period(mostly_lost.samples);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("tracked in only"), std::string::npos) << p.error();
}

TEST(Stillness, ATimeGapLongerThanMaxGapRestarts) {
  StillnessDetector d;
  for (int i = 0; i < 20; ++i) d.add({i * 33.0, {0, 0, 0}, TrackStatus::tracking});
  // 600 ms without samples (the tracker was not running): the window starts again.
  StillProgress p = d.add({20 * 33.0 + 600, {0, 0, 0}, TrackStatus::tracking});
  EXPECT_EQ(p.state, StillState::moving);
  EXPECT_EQ(p.still_ms, 0.0);
}

TEST(Acquisition, DigitisesTheFourLandmarksInOrder) {
  const std::vector<Eigen::Vector3d> truth = {
      {113, 0, 0}, {-113, 0, 0}, {14, 0, -88}, {-14, 0, -88}};
  Stream s;
  s.tip = {0, 200, 0};
  for (const auto& p : truth) {
    s.move_to(p, 700);
    s.still(p, 1300);
  }
  LandmarkAcquisition acq;
  std::vector<CapturedLandmark> captured;
  for (const TipSample& t : s.samples) {
    const auto step = acq.add(t);
    if (step.captured) captured.push_back(*step.captured);
  }
  ASSERT_TRUE(acq.complete());
  ASSERT_EQ(captured.size(), 4u);
  const std::vector<Landmark> order = {Landmark::asis_right, Landmark::asis_left,
                                       Landmark::pubic_tubercle_right,
                                       Landmark::pubic_tubercle_left};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(captured[i].landmark, order[i]);
    EXPECT_LT((captured[i].period.point - truth[i]).norm(), 0.2) << i;
  }
  const PelvicLandmarks l = acq.landmarks();
  EXPECT_LT((*l.symphysis_point() - Eigen::Vector3d(0, 0, -88)).norm(), 0.2);
}

TEST(Acquisition, RestingOnOnePlaceNeverGivesTwoLandmarks) {
  Stream s;
  s.still({113, 0, 0}, 5000);
  LandmarkAcquisition acq;
  int captures = 0;
  bool waited = false;
  for (const TipSample& t : s.samples) {
    const auto step = acq.add(t);
    captures += step.captured ? 1 : 0;
    waited = waited || step.waiting_for_move;
  }
  EXPECT_EQ(captures, 1);
  EXPECT_TRUE(waited);
  EXPECT_EQ(acq.current(), Landmark::asis_left);
}

TEST(Acquisition, RedoAndSymphysisOrder) {
  AcquisitionParams params;
  params.use_symphysis = true;
  LandmarkAcquisition acq(params);
  ASSERT_EQ(acq.order().size(), 3u);
  EXPECT_EQ(acq.order().back(), Landmark::symphysis);
  Stream s;
  s.tip = {0, 100, 0};
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(113, 0, 0), Eigen::Vector3d(-113, 0, 0), Eigen::Vector3d(0, 0, -88)}) {
    s.move_to(p, 600);
    s.still(p, 1200);
  }
  for (const TipSample& t : s.samples) acq.add(t);
  ASSERT_TRUE(acq.complete());
  acq.redo(Landmark::asis_left);
  EXPECT_EQ(acq.current(), Landmark::asis_left);
  Stream again;
  again.rng.seed(5);
  again.t = s.t;
  again.tip = s.tip;
  again.move_to({-110, 3, 0}, 600);
  again.still({-110, 3, 0}, 1200);
  for (const TipSample& t : again.samples) acq.add(t);
  ASSERT_TRUE(acq.complete());
  EXPECT_LT((acq.landmarks().asis_left - Eigen::Vector3d(-110, 3, 0)).norm(), 0.2);
}

// A tip measured as pmd-224 measures it in the thr scene (about 2.2 mm 3D scatter per frame,
// the filters' own figure), at 30 Hz: still on the landmark, or sliding 15 mm in a second.
std::vector<TipSample> noisy_tip(double sigma_3d, double slide_mm_per_s, bool with_variance,
                                 std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, sigma_3d / std::sqrt(3.0));
  const Eigen::Vector3d landmark(120, -40, 30);
  std::vector<TipSample> out;
  for (int i = 0; i < 60; ++i) {
    TipSample s;
    s.t_ms = i * 1000.0 / 30.0;
    s.tip = landmark + Eigen::Vector3d(slide_mm_per_s * s.t_ms / 1000.0, 0, 0) +
            Eigen::Vector3d(g(rng), g(rng), g(rng));
    s.variance = with_variance ? sigma_3d * sigma_3d : 0.0;
    out.push_back(s);
  }
  return out;
}

TEST(StillCapture, NoisySensorStillTipIsCapturedOnItsOwnVariance) {
  int captured = 0, captured_fixed = 0;
  double error_sum = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto with = find_still_period(noisy_tip(2.2, 0.0, true, seed));
    const auto without = find_still_period(noisy_tip(2.2, 0.0, false, seed));
    if (with) {
      ++captured;
      error_sum += (with->point - Eigen::Vector3d(120, -40, 30)).norm();
    }
    captured_fixed += static_cast<bool>(without);
  }
  EXPECT_EQ(captured, 20);
  EXPECT_EQ(captured_fixed, 0) << "a fixed 1 mm spread refuses a still tip seen with 2 mm noise";
  // The mean of >= 30 samples: about 2.2 / sqrt(30) = 0.4 mm from the landmark.
  EXPECT_LT(error_sum / 20, 0.8);
}

TEST(StillCapture, SlidingTipIsNotStillDespiteTheNoise) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    EXPECT_FALSE(find_still_period(noisy_tip(2.2, 15.0, true, seed))) << seed;
  }
}

}  // namespace
}  // namespace tofnav::nav
