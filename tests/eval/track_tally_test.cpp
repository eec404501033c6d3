// What a run keeps for its report: `track` no per-frame scores, the eval jobs every frame's;
// the marker tools' errors in bounded memory.
#include "eval/track_tally.hpp"

#include <gtest/gtest.h>

namespace tofnav::eval {
namespace {

/// Frame `k`: the impactor tracked `k % 7` mm off its truth, the reference DRF `k % 5` mm off.
void tally(int k, TrackTally& t) {
  sensor::Frame frame;
  frame.index = k;
  frame.truth.emplace();
  frame.truth->objects["impactor"].visible_fraction = 1.0;
  frame.truth->objects["drf"] = sensor::ObjectTruth{};
  pipeline::FrameResult r;
  r.index = k;
  r.has_instrument = true;
  r.instrument.status = TrackStatus::tracking;
  r.instrument.model_to_camera.translation().x() = k % 7;
  r.instrument.ms = 1.0 + k % 3;
  pipeline::ToolPose drf{"pelvic-drf", TrackStatus::tracking};
  drf.to_camera.translation().y() = k % 5;
  r.tools.push_back(drf);
  tally_frame("pelvic-drf", frame, r, t);
}

TEST(TrackTally, TrackKeepsNoFrameScoresAndTheEvalJobsKeepEveryOne) {
  TrackTally track, job;
  job.keep_scores = true;
  for (int k = 0; k < 40000; ++k) tally(k, track), tally(k, job);
  EXPECT_TRUE(track.scores.empty());
  ASSERT_EQ(job.scores.size(), 40000u);
  // The kept scores give the tally's own evaluation again (what the merge does with them).
  pose::PoseEvaluation again;
  add_scores(job.scores, again);
  const pose::EvaluationReport a = track.evaluation.report(), b = again.report();
  EXPECT_EQ(a.frames, 40000);
  EXPECT_EQ(a.correct, b.correct);
  EXPECT_EQ(a.position_error_mm.mean, b.position_error_mm.mean);
  EXPECT_EQ(a.position_error_mm.p95, b.position_error_mm.p95);
  EXPECT_EQ(a.position_error_mm.p95, 6.0);  // k % 7: 0 ... 6 mm, 1/7 of the frames at 6
  EXPECT_LE(track.evaluation.held(), 3 * ErrorAccumulator::kDefaultCap);
}

TEST(TrackTally, AToolsErrorsAreSummarisedInBoundedMemory) {
  TrackTally t;
  for (int k = 0; k < 40000; ++k) tally(k, t);
  const ToolErrors& e = t.tool_errors.at("pelvic-drf");
  EXPECT_EQ(e.frames_with_truth, 40000);
  EXPECT_EQ(e.tracking, 40000);
  EXPECT_EQ(e.translation_mm.held(), ErrorAccumulator::kDefaultCap);
  const ErrorStats s = e.translation_mm.stats();
  EXPECT_EQ(s.count, 40000);
  EXPECT_NEAR(s.mean, 2.0, 1e-12);  // 0 ... 4 mm, equally often
  EXPECT_EQ(s.max, 4.0);
  EXPECT_EQ(s.p95, 4.0);
}

}  // namespace
}  // namespace tofnav::eval
