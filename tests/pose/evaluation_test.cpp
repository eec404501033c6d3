// PoseEvaluation over long runs: bounded memory, the same report as the per-frame figures.
#include "pose/evaluation.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace tofnav::pose {
namespace {

Eigen::Isometry3d shifted(double mm) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation().x() = mm;
  return t;
}

TEST(PoseEvaluation, AShortRunReportsExactlyTheSummaryOfItsFrames) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  PoseEvaluation evaluation;
  std::vector<double> centre, ms;
  const Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 500; ++k) {
    const double d = u(rng), t = u(rng);
    evaluation.add(TrackStatus::tracking, shifted(d), &truth, 1.0, t);
    centre.push_back(d);
    ms.push_back(t);
  }
  const EvaluationReport r = evaluation.report();
  const ErrorStats expected = summarize(centre);
  EXPECT_EQ(r.position_error_mm.mean, expected.mean);
  EXPECT_EQ(r.position_error_mm.sd, expected.sd);
  EXPECT_EQ(r.position_error_mm.p95, expected.p95);
  EXPECT_EQ(r.position_error_mm.max, expected.max);
  EXPECT_EQ(r.ms_median, quantile(ms, 0.5));
  EXPECT_EQ(r.ms_p95, quantile(ms, 0.95));
  EXPECT_EQ(r.correct + r.false_poses, 500);
}

TEST(PoseEvaluation, AMillionFramesHoldAtMostTheCapsAndKeepTheirFigures) {
  // Centre errors and times uniform in [0, 1] (mm, ms): p95 0.95, median 0.5.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PoseEvaluation evaluation;
  const Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 1000000; ++k)
    evaluation.add(TrackStatus::tracking, shifted(u(rng)), &truth, 1.0, u(rng));
  EXPECT_LE(evaluation.held(), 3 * ErrorAccumulator::kDefaultCap);
  const EvaluationReport r = evaluation.report();
  EXPECT_EQ(r.frames, 1000000);
  EXPECT_EQ(r.correct, 1000000);
  EXPECT_EQ(r.position_error_mm.count, 1000000);
  EXPECT_NEAR(r.position_error_mm.mean, 0.5, 0.002);
  EXPECT_NEAR(r.position_error_mm.p95, 0.95, 0.01);
  EXPECT_NEAR(r.ms_median, 0.5, 0.01);
  EXPECT_NEAR(r.ms_p95, 0.95, 0.01);
  EXPECT_EQ(r.axis_error_deg.max, 0.0);
}

}  // namespace
}  // namespace tofnav::pose
