// BackgroundConfig::instrument_hold_ms: a still impactor whose verified poses a pipeline check
// refuses for a while is not learnt as static scene meanwhile. The scene: a fixed camera, a
// DRF on a block, the impactor held at one axis for 1 s, then at an axis 50 deg away, still.
// The motion gate (20 deg + 20 deg/s) refuses the new axis for its first 1.5 s; the tracker
// verifies it on every detection. Learnt in the frames between those detections, the
// impactor became background and was never searched for again (the phantom study's atlas
// subject 9 ended without a final record that way, the foreground-share check refusing).

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "drf/marker_geometry_io.hpp"
#include "pipeline/pipeline.hpp"
#include "pose/evaluation.hpp"
#include "sim/embedded_data.hpp"
#include "sim/impactor.hpp"
#include "sim/simulator.hpp"

namespace tofnav::pipeline {
namespace {

constexpr int kFrames = 120, kJump = 30;  // 30 fps: the jump at 1 s

const char* kScene = R"({
  "name": "held-still", "preset": "azure-nfov", "frames": 120, "fps": 30, "seed": 3,
  "supersampling": 1, "color": false,
  "camera": {"motion": "fixed", "pose": {"position": [0, -650, 350], "look_at": [0, 0, 100]}},
  "objects": [
    {"name": "table", "shape": "box", "params": {"size": [1000, 800, 20]},
     "pose": {"position": [0, 0, -10]}, "material": {"albedo": 0.5}},
    {"name": "block", "shape": "box", "params": {"size": [220, 160, 90]},
     "pose": {"position": [0, 40, 45]}, "material": {"albedo": 0.6}},
    {"name": "drf", "shape": "drf", "pose": {"position": [150, 0, 140], "rotation_vector_deg": [60, 0, 0]}},
    {"name": "impactor", "shape": "impactor", "interpolation": "step",
     "poses": [{"t_ms": 0, "position": [-40, -60, 160], "z_axis": [0, -1, 1]},
               {"t_ms": 1000, "position": [-40, -60, 160], "z_axis": [1, -0.3, 1]}]}]
})";

struct Seen {
  TrackStatus status = TrackStatus::lost;
  std::string rejected;
  double axis_deg = 180;  ///< against the truth
};

std::optional<PipelineConfig> config_with_hold(double hold_ms, bool worker) {
  PipelineConfig config;
  const auto text = sim::embedded_data("markers/pelvic-drf.json");
  EXPECT_TRUE(text);
  if (!text) return std::nullopt;
  auto g = drf::parse_marker_geometry_json(*text, "markers/pelvic-drf.json");
  EXPECT_TRUE(g) << g.error();
  if (!g) return std::nullopt;
  config.tools.push_back(std::move(*g));
  config.reference = "pelvic-drf";
  auto model = pose::build_model(sim::impactor_mesh());
  EXPECT_TRUE(model) << model.error();
  if (!model) return std::nullopt;
  config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  config.acquisition.max_turn_rate_deg_s = 20;
  config.acquisition.gate_margin_deg = 20;
  config.background.instrument_hold_ms = hold_ms;
  config.detect_on_worker = worker;
  return config;
}

/// With `worker`: detection on the pipeline's worker, each frame processed once the detection
/// started on the frame before has finished.
std::vector<Seen> run_scene(double hold_ms, bool worker) {
  auto scenario = sim::parse_scenario(kScene, "held-still.json");
  EXPECT_TRUE(scenario) << scenario.error();
  auto config = config_with_hold(hold_ms, worker);
  if (!scenario || !config) return {};
  auto source = sim::make_source(scenario->scene, scenario->preset, scenario->options);
  EXPECT_TRUE(source) << source.error();
  if (!source) return {};
  auto pipe = Pipeline::create((*source)->info(), std::move(*config));
  EXPECT_TRUE(pipe) << pipe.error();
  if (!pipe) return {};
  std::vector<Seen> out;
  while (auto frame = (*source)->next()) {
    EXPECT_TRUE(*frame) << frame->error();
    if (!*frame) break;
    while (pipe->detection_running()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const FrameResult r = pipe->process(frame->value());
    EXPECT_EQ(r.reference_status, TrackStatus::tracking) << "frame " << r.index;
    Seen s{r.instrument.status, std::string(r.instrument.rejected)};
    if (r.truth && r.truth->objects.count("impactor"))
      s.axis_deg =
          pose::pose_error(r.instrument.model_to_camera, r.truth->objects.at("impactor").to_camera)
              .axis_deg;
    out.push_back(s);
  }
  return out;
}

/// Frames in [first, last) tracked within 2 deg of the truth.
int tracked(const std::vector<Seen>& seen, int first, int last) {
  int n = 0;
  for (int i = first; i < last && i < int(seen.size()); ++i)
    n += seen[i].status == TrackStatus::tracking && seen[i].axis_deg < 2.0;
  return n;
}

void expect_held_then_tracked(bool worker) {
  const std::vector<Seen> held = run_scene(1000, worker);
  ASSERT_EQ(held.size(), std::size_t(kFrames));
  EXPECT_GE(tracked(held, 5, kJump), kJump - 5 - 2);  // the first axis
  // The gate refused the new axis (its detections verified, then "turn rate").
  int gated = 0;
  for (int i = kJump; i < kJump + 30; ++i) gated += held[i].rejected == "turn rate";
  EXPECT_GE(gated, 3);
  EXPECT_EQ(tracked(held, kJump, kJump + 30), 0);
  // Open after 1.5 s (45 frames): tracked on from there.
  EXPECT_GE(tracked(held, kJump + 50, kFrames), kFrames - kJump - 50 - 2);
}

TEST(BackgroundHold, AStillImpactorRefusedByTheMotionGateIsTrackedOnceTheGateOpens) {
  expect_held_then_tracked(false);
  // Without the hold, the same scene loses the impactor to the background for good.
  const std::vector<Seen> learnt = run_scene(0, false);
  ASSERT_EQ(learnt.size(), std::size_t(kFrames));
  EXPECT_LE(tracked(learnt, kJump + 50, kFrames), 4);
}

// (The worker learns only frames with a pose or found empty, so without the hold it keeps
// the impactor here too; with it, it must still track it.)
TEST(BackgroundHold, OnTheWorkerTheRefusedImpactorIsTrackedOnceTheGateOpens) {
  expect_held_then_tracked(true);
}

}  // namespace
}  // namespace tofnav::pipeline
