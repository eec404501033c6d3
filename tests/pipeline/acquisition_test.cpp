// The pipeline's confirmation of a first acquisition (AcquisitionConfig): on the simulated lab
// scene (azure-nfov, 700 mm; the impactor jumps to a new orientation every 10 frames) the
// first frame of each orientation is `tracking` but not yet confirmed, the next one confirmed,
// and every pose agrees with the scene's truth. A first acquisition below acquire_min_score is
// held back as `unverified` ("acquisition"), confirms nothing and is not tracked on from.
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/pipeline.hpp"
#include "pose/evaluation.hpp"
#include "sim/impactor.hpp"
#include "sim/simulator.hpp"

namespace tofnav::pipeline {
namespace {

struct Seen {
  TrackStatus status = TrackStatus::lost;
  bool confirmed = false;
  bool redetected = false;  ///< detection from scratch ran
  std::string rejected;
  double axis_deg = 180, centre_mm = 1e9;  ///< against the truth
};

/// With `worker`: detection on the pipeline's worker thread; each frame is processed once the
/// detection started on the frame before has finished (a detection that takes one frame).
std::vector<Seen> run_lab(const AcquisitionConfig& acquisition, int frames, bool worker = false) {
  sim::SceneRequest req;
  req.scene = "lab";
  req.preset = "azure-nfov";
  req.distance_mm = 700;
  req.frames = frames;
  auto source = sim::make_scene_source(req);
  EXPECT_TRUE(source) << source.error();
  std::vector<Seen> out;
  if (!source) return out;
  PipelineConfig config;  // no marker tools: the instrument alone
  auto model = pose::build_model(sim::impactor_mesh());
  EXPECT_TRUE(model) << model.error();
  if (!model) return out;
  config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  config.acquisition = acquisition;
  config.detect_on_worker = worker;
  auto pipe = Pipeline::create((*source)->info(), std::move(config));
  EXPECT_TRUE(pipe) << pipe.error();
  if (!pipe) return out;
  while (auto frame = (*source)->next()) {
    EXPECT_TRUE(*frame) << frame->error();
    if (!*frame) return out;
    while (pipe->detection_running()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const FrameResult r = pipe->process(frame->value());
    Seen s;
    s.status = r.instrument.status;
    s.confirmed = r.instrument_confirmed;
    s.redetected = r.instrument.redetected;
    s.rejected = std::string(r.instrument.rejected);
    if (r.truth) {
      const auto it = r.truth->objects.find("impactor");
      EXPECT_TRUE(it != r.truth->objects.end());
      if (it != r.truth->objects.end()) {
        const pose::PoseError e =
            pose::pose_error(r.instrument.model_to_camera, it->second.to_camera);
        s.axis_deg = e.axis_deg;
        s.centre_mm = e.centre_mm;
      }
    }
    out.push_back(s);
  }
  return out;
}

TEST(PipelineAcquisition, AFirstAcquisitionIsTrackingAndTheNextFrameConfirmsIt) {
  const std::vector<Seen> seen = run_lab({}, 20);
  ASSERT_EQ(seen.size(), 20u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(seen[i].status, TrackStatus::tracking) << seen[i].rejected;
    EXPECT_LE(seen[i].axis_deg, 5.0);
    EXPECT_LE(seen[i].centre_mm, 10.0);
    // Frames 0 and 10 start an orientation: nothing before them agrees.
    EXPECT_EQ(seen[i].confirmed, i % 10 != 0);
  }
}

TEST(PipelineAcquisition, AWeakFirstAcquisitionIsHeldBackAndConfirmsNothing) {
  AcquisitionConfig strict;
  strict.acquire_min_score = 1.01;  // no score reaches it: every acquisition is weak
  const std::vector<Seen> seen = run_lab(strict, 6);
  ASSERT_EQ(seen.size(), 6u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_NE(seen[i].status, TrackStatus::tracking);
    EXPECT_FALSE(seen[i].confirmed);
    // The refused pose is forgotten, so each frame detects afresh, until three failures in a
    // row pace it (AcquisitionConfig::pace_after_failures, redetect_every): frames 3 and 4
    // run no detection.
    EXPECT_EQ(seen[i].redetected, i != 3 && i != 4);
    if (i != 3 && i != 4) {
      EXPECT_EQ(seen[i].status, TrackStatus::unverified);
      EXPECT_EQ(seen[i].rejected, "acquisition");
    } else {
      EXPECT_EQ(seen[i].status, TrackStatus::lost);
    }
  }
}

TEST(PipelineAcquisition, OnTheWorkerADetectionIsVerifiedOnTheNextFrameBeforeItIsTaken) {
  const std::vector<Seen> seen = run_lab({}, 20, true);
  ASSERT_EQ(seen.size(), 20u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    // Frames 0 and 10 start an orientation: the frame itself only hands its cloud to the
    // worker (nothing is tracked from the old pose); the next frame tracks from the worker's
    // pose, verified on that frame, and the one after confirms it.
    const std::size_t k = i % 10;
    if (k == 0) {
      EXPECT_NE(seen[i].status, TrackStatus::tracking);
      continue;
    }
    EXPECT_EQ(seen[i].status, TrackStatus::tracking) << seen[i].rejected;
    EXPECT_EQ(seen[i].redetected, k == 1);
    EXPECT_EQ(seen[i].confirmed, k != 1);
    EXPECT_LE(seen[i].axis_deg, 5.0);
    EXPECT_LE(seen[i].centre_mm, 10.0);
  }
}

}  // namespace
}  // namespace tofnav::pipeline
