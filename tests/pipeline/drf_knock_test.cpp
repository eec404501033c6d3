// Issue 21: the DRF knocked on the bone mid-navigation is detected from the depth (the surface
// around the DRF no longer where it was in DRF coordinates, drf::AnchorCheck) and shown: the
// registration is invalid, no cup angle is current after it, the journal has the event. And no
// false alarm on the normal thr workflow (azure-nfov, pmd-224) nor with a hand-held camera.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "drf/marker_geometry_io.hpp"
#include "pipeline/navigation_run.hpp"
#include "pipeline/pipeline.hpp"
#include "sim/embedded_data.hpp"
#include "sim/impactor.hpp"
#include "sim/simulator.hpp"
#include "support/data.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;

drf::MarkerGeometry tool(const std::string& name) {
  const std::string file = "markers/" + name + ".json";
  auto g = drf::parse_marker_geometry_json(*sim::embedded_data(file), file);
  EXPECT_TRUE(g) << g.error();
  return *g;
}

PipelineConfig marker_config() {
  PipelineConfig config;
  config.tools = {tool("pelvic-drf"), tool("pointer")};
  config.reference = "pelvic-drf";
  return config;
}

struct AnchorRun {
  std::vector<int> moved_frames;    ///< frames whose check said `moved`
  std::vector<int> suspect_frames;  ///< frames whose check said `suspect`
  std::vector<int> checked_frames;  ///< frames with enough surface in view for a verdict
  int checked = 0, frames = 0;
  /// Over the watched frames before any `moved`: the mean fit's and a frame's own fit's largest.
  double max_shift_mm = 0, max_turn_deg = 0, max_frame_shift_mm = 0, max_frame_turn_deg = 0;
};

/// The marker stage only (the check needs nothing else) over a simulated scene, or with the
/// markerless impactor too (`instrument`).
AnchorRun run_markers(const sim::SceneRequest& req, bool instrument = false) {
  AnchorRun out;
  auto source = sim::make_scene_source(req);
  EXPECT_TRUE(source) << source.error();
  if (!source) return out;
  PipelineConfig config = marker_config();
  if (instrument) {
    auto model = pose::build_model(sim::impactor_mesh());
    EXPECT_TRUE(model) << model.error();
    if (!model) return out;
    config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  }
  auto pipe = Pipeline::create((*source)->info(), std::move(config));
  EXPECT_TRUE(pipe) << pipe.error();
  if (!pipe) return out;
  while (auto frame = (*source)->next()) {
    if (!*frame) continue;
    const FrameResult r = pipe->process(frame->value());
    ++out.frames;
    if (!r.drf_anchor) continue;
    out.checked += r.drf_anchor->checked;
    if (r.drf_anchor->checked) out.checked_frames.push_back(r.index);
    const drf::AnchorState state = r.drf_anchor->state;
    if (state == drf::AnchorState::moved) out.moved_frames.push_back(r.index);
    if (state == drf::AnchorState::suspect) out.suspect_frames.push_back(r.index);
    if (out.moved_frames.empty() &&
        (state == drf::AnchorState::watching || state == drf::AnchorState::suspect)) {
      out.max_shift_mm = std::max(out.max_shift_mm, r.drf_anchor->shift_mm);
      out.max_turn_deg = std::max(out.max_turn_deg, r.drf_anchor->turn_deg);
      out.max_frame_shift_mm = std::max(out.max_frame_shift_mm, r.drf_anchor->frame_shift_mm);
      out.max_frame_turn_deg = std::max(out.max_frame_turn_deg, r.drf_anchor->frame_turn_deg);
    }
  }
  const auto list = [](const std::vector<int>& frames) {
    std::string text;
    for (int i : frames) text += " " + std::to_string(i);
    return text;
  };
  std::printf(
      "[ %s %s ] %d frames, %d checked, moved at [%s ], suspect at [%s ], watched before: "
      "max %.2f mm %.2f deg (one frame's fit %.2f mm %.2f deg)\n",
      req.scene.c_str(), req.preset.c_str(), out.frames, out.checked,
      list(out.moved_frames).c_str(), list(out.suspect_frames).c_str(), out.max_shift_mm,
      out.max_turn_deg, out.max_frame_shift_mm, out.max_frame_turn_deg);
  return out;
}

sim::SceneRequest thr(const std::string& preset, int frames) {
  sim::SceneRequest req;
  req.scene = "thr";
  req.preset = preset;
  req.frames = frames;
  req.color = false;
  return req;
}

TEST(DrfKnockScene, TheTruthsDrfToPelvisChangesAtTheKnockOnly) {
  sim::SceneRequest req = thr("pmd-224", 40);
  req.drf_knock = sim::DrfKnock{500, 5, 3, 30};
  auto source = sim::make_simulated_source(req);
  ASSERT_TRUE(source) << source.error();
  const auto drf_to_pelvis = [&](int i) {
    const sim::RenderedFrame f = (*source)->render(i);
    const auto& o = f.truth.objects;
    return Eigen::Isometry3d(o.at("pelvis").to_camera.inverse() * o.at("drf").to_camera);
  };
  const Eigen::Isometry3d before = drf_to_pelvis(0), still = drf_to_pelvis(14),
                          after = drf_to_pelvis(17), later = drf_to_pelvis(30);
  EXPECT_LT((before.matrix() - still.matrix()).norm(), 1e-6);  // frame 14: 467 ms
  EXPECT_NEAR((after.translation() - before.translation()).norm(), 5.0, 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(before.linear().transpose() * after.linear()).angle() * 180 /
                  std::numbers::pi,
              3.0, 1e-6);
  EXPECT_LT((after.matrix() - later.matrix()).norm(), 1e-6);
  sim::SceneRequest lab;
  lab.drf_knock = sim::DrfKnock{};
  EXPECT_FALSE(sim::build_scene(lab)) << "the lab scene has no DRF to knock";
}

TEST(DrfAnchor, NoFalseAlarmOnTheThrWorkflowAzureNfov) {
  const AnchorRun r = run_markers(thr("azure-nfov", 560));
  EXPECT_TRUE(r.moved_frames.empty());
  EXPECT_TRUE(r.suspect_frames.empty());
  EXPECT_GT(r.checked, 400) << "the check must actually run";
}

TEST(DrfAnchor, NoFalseAlarmOnTheThrWorkflowPmd224) {
  const AnchorRun r = run_markers(thr("pmd-224", 560));
  EXPECT_TRUE(r.moved_frames.empty());
  EXPECT_GT(r.checked, 400);
  // One frame's own fit is noisier than the mean, and pmd-224's DRF pose comes back from an
  // unverified frame more than 1 mm away: a frame in doubt costs its reading only.
  EXPECT_LE(r.suspect_frames.size(), static_cast<std::size_t>(r.checked / 50))
      << "measured 7 of 554";
}

TEST(DrfAnchor, NoFalseAlarmWithAHandHeldCamera) {
  sim::SceneRequest req;
  req.scene = "handheld";
  req.preset = "azure-nfov";
  req.frames = 300;
  req.color = false;
  const AnchorRun r = run_markers(req);
  EXPECT_TRUE(r.moved_frames.empty());
  EXPECT_TRUE(r.suspect_frames.empty());
  EXPECT_GT(r.checked, 200);
}

// The impactor approaching the acetabulum moves within the surface around the DRF: it is not
// bone, and before it was left out it read as the DRF moving (2.5 mm at frame 29 here).
TEST(DrfAnchor, NoFalseAlarmWhileTheImpactorMovesNearTheDrfOnThePhantom) {
  sim::SceneRequest req;
  req.scene = "phantom";
  req.atlas_subject = 3;
  req.supersampling = 1;
  req.frames = 60;
  req.color = false;
  const AnchorRun r = run_markers(req, true);
  EXPECT_TRUE(r.moved_frames.empty());
  EXPECT_TRUE(r.suspect_frames.empty());
  EXPECT_LT(r.max_frame_shift_mm, 1.0) << "measured 0.21";
  EXPECT_GT(r.checked, 50);
}

TEST(DrfAnchor, AKnockIsDetectedWithinAFewFramesOnPmd224) {
  sim::SceneRequest req = thr("pmd-224", 500);
  const int knock_frame = 450;
  req.drf_knock = sim::DrfKnock{knock_frame * 1000.0 / 30.0, 5, 3, 30};
  const AnchorRun r = run_markers(req);
  ASSERT_EQ(r.moved_frames.size(), 1u);
  EXPECT_GE(r.moved_frames[0], knock_frame);
  EXPECT_LE(r.moved_frames[0], knock_frame + 8);
  // Within one frame: the first frame checked after the knock is already in doubt (the knock
  // starts at frame knock_frame's time and is over by the next frame's).
  const auto first =
      std::lower_bound(r.checked_frames.begin(), r.checked_frames.end(), knock_frame + 1);
  ASSERT_NE(first, r.checked_frames.end());
  const bool doubted =
      std::binary_search(r.suspect_frames.begin(), r.suspect_frames.end(), *first) ||
      *first == r.moved_frames[0];
  EXPECT_TRUE(doubted) << "frame " << *first << ", the first checked after the knock";
}

// The whole workflow on azure-nfov with the DRF knocked in the hold phase (frame 480, 16 s).
TEST(DrfKnockNavigation, TheRegistrationIsInvalidAndNoAngleIsShownAfterTheKnock) {
#ifdef TOFNAV_SANITIZED
  GTEST_SKIP() << "530 rendered frames: measured in the normal build";
#endif
  const int knock_frame = 480;
  sim::SceneRequest req = thr("azure-nfov", 530);
  req.drf_knock = sim::DrfKnock{knock_frame * 1000.0 / 30.0, 5, 3, 30};
  auto source = sim::make_scene_source(req);
  ASSERT_TRUE(source) << source.error();
  PipelineConfig config = marker_config();
  auto model = pose::build_model(sim::impactor_mesh());
  ASSERT_TRUE(model) << model.error();
  config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  auto pipe = Pipeline::create((*source)->info(), std::move(config));
  ASSERT_TRUE(pipe) << pipe.error();
  const fs::path dir = test::scratch_dir("drf_knock_navigation");
  NavigationRunOptions o;
  o.journal = dir / "session.db";
  o.report_dir = dir / "report";
  for (const char* s : {"", "-wal", "-shm"}) fs::remove(o.journal.string() + s);
  auto run = NavigationRun::start(o);
  ASSERT_TRUE(run) << run.error();
  std::optional<int> detected, journaled, first_checked;
  std::string first_checked_status;
  int current_before = 0, current_after = 0, current_between = 0, valid_after = 0;
  run->on_frame([&](const NavigationFrameReport& f) {
    for (const auto& [seq, kind] : f.acks)
      if (kind == "drf_moved" && seq > 0) journaled = f.index;
    if (!detected && f.registration == "invalid") detected = f.index;
    const auto& anchor = f.result->drf_anchor;
    if (f.index > knock_frame && !first_checked && anchor && anchor->checked) {
      first_checked = f.index;
      first_checked_status = f.registration == "invalid" ? "invalid"
                             : f.display                 ? f.display->reason
                                                         : "no display";
    }
    const bool current = f.display && f.display->is_current();
    if (detected) {
      current_after += current;
      valid_after += f.registration != "invalid";
    } else {
      (f.index < knock_frame ? current_before : current_between) += current;
    }
  });
  while (auto frame = (*source)->next()) {
    if (*frame) run->consume(pipe->process(frame->value()));
  }
  ASSERT_TRUE(detected) << "the knock was never detected";
  std::printf(
      "[ knock azure-nfov ] at frame %d, detected at %d; current readings: %d before, "
      "%d between, %d after\n",
      knock_frame, *detected, current_before, current_between, current_after);
  EXPECT_GE(*detected, knock_frame);
  EXPECT_LE(*detected, knock_frame + 8);
  EXPECT_EQ(journaled, detected) << "the event is journaled in the frame it is detected";
  ASSERT_TRUE(first_checked);
  EXPECT_TRUE(first_checked_status == "invalid" ||
              first_checked_status.find("the DRF may have moved on the bone") != std::string::npos)
      << "frame " << *first_checked
      << ", the first checked after the knock: " << first_checked_status;
  EXPECT_GT(current_before, 20) << "navigation showed readings before the knock";  // measured 31
  EXPECT_EQ(current_after, 0) << "no reading is current after the knock";
  EXPECT_EQ(valid_after, 0) << "the registration stays invalid until registered again";
  EXPECT_EQ(run->session().phase(), nav::Phase::pelvic_registration);
  EXPECT_NE(run->next_step().find("register again"), std::string::npos) << run->next_step();
}

}  // namespace
}  // namespace tofnav::pipeline
