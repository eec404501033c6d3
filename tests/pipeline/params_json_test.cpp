// TrackerParams as JSON (src/pipeline/params_json): every default written and read back,
// partial files, and hostile input refused with the file and the key named.
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pipeline/params_json.hpp"

namespace tofnav::pipeline {
namespace {

std::string error_of(const std::string& text) {
  const Result<pose::TrackerParams> r = parse_tracker_params(text, "params.json");
  EXPECT_FALSE(r.ok()) << text;
  return r.error();
}

TEST(ParamsJson, EveryDefaultIsWrittenAndReadBack) {
  const pose::TrackerParams defaults;
  const std::string text = tracker_params_json(defaults);
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["icp"]["max_iterations"], defaults.icp.max_iterations);
  EXPECT_EQ(j["noisy"]["confirm"]["frames"], defaults.noisy.confirm.frames);
  EXPECT_EQ(j["accept"]["anchor"]["min_score"], defaults.accept.anchor.min_score);
  EXPECT_EQ(j["detector"]["seed"], defaults.detector.seed);
  EXPECT_EQ(j["noisy"]["slide"]["enabled"], true);
  const Result<pose::TrackerParams> back = parse_tracker_params(text, "defaults");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(tracker_params_json(*back), text);
}

TEST(ParamsJson, EveryFieldChangedSurvivesTheRoundTrip) {
  // Each leaf of the defaults' JSON changed (numbers + 1, booleans flipped): the text read
  // back writes the same text, so no field is lost or written to another.
  nlohmann::json j = nlohmann::json::parse(tracker_params_json({}));
  int leaves = 0;
  std::function<void(nlohmann::json&)> change = [&](nlohmann::json& node) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      nlohmann::json& value = it.value();
      if (value.is_object()) {
        change(value);
      } else if (value.is_boolean()) {
        value = !value.get<bool>();
      } else if (value.is_number_integer()) {
        value = value.get<std::int64_t>() + 1 + leaves;
      } else {
        value = value.get<double>() + 1.5 + leaves;
      }
      leaves += value.is_object() ? 0 : 1;
    }
  };
  change(j);
  EXPECT_GT(leaves, 100);
  const Result<pose::TrackerParams> p = parse_tracker_params(j.dump(), "changed");
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_EQ(nlohmann::json::parse(tracker_params_json(*p)), j);
}

TEST(ParamsJson, APartialFileChangesOnlyWhatItGives) {
  const Result<pose::TrackerParams> p = parse_tracker_params(
      R"({"icp": {"max_iterations": 12}, "noisy": {"slide": {"enabled": false}}})", "partial");
  ASSERT_TRUE(p.ok()) << p.error();
  pose::TrackerParams expected;
  expected.icp.max_iterations = 12;
  expected.noisy.slide.enabled = false;
  EXPECT_EQ(tracker_params_json(*p), tracker_params_json(expected));
  pose::TrackerParams base;
  base.max_depth_mm = 1200;
  const Result<pose::TrackerParams> on_base = parse_tracker_params("{}", "empty", base);
  ASSERT_TRUE(on_base.ok());
  EXPECT_EQ(on_base->max_depth_mm, 1200);
}

TEST(ParamsJson, UnknownKeysAreRefusedByName) {
  // The error names the key and the keys known at its level.
  EXPECT_EQ(error_of(R"({"icp": {"max_iterationz": 3}})"),
            "params.json: icp.max_iterationz: unknown field (known: max_iterations, "
            "initial_gate_mm, min_gate_mm, search_radius_px, converged_mm, damping, min_inliers, "
            "self_occlusion, free_space_reach_px, free_space_band)");
  EXPECT_EQ(error_of(R"({"icpp": {}})")
                .rfind("params.json: icpp: unknown field (known: normals, "
                       "detector, icp, verify, ",
                       0),
            0u)
      << error_of(R"({"icpp": {}})");
  EXPECT_EQ(error_of(R"({"noisy": {"confirm": {"frame": 2}}})"),
            "params.json: noisy.confirm.frame: unknown field (known: frames, min_score, "
            "min_anchor_score, min_anchor_support, near_mm, near_deg)");
  // Deleted switches are unknown too.
  EXPECT_EQ(error_of(R"({"slide_search_tracked": true})")
                .rfind("params.json: slide_search_tracked: unknown field (known: ", 0),
            0u);
}

TEST(ParamsJson, WrongTypesAndNumbersThatAreNotFiniteAreRefused) {
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": "30"}})"),
            "params.json: icp.max_iterations: expected an integer, got string");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 2.5}})"),
            "params.json: icp.max_iterations: expected an integer, got 2.5");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 1e20}})"),
            "params.json: icp.max_iterations: expected an integer, got 1e+20");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 100000000000000000000}})"),
            "params.json: icp.max_iterations: expected an integer, got 1e+20");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 3000000000}})"),
            "params.json: icp.max_iterations: must be in [-2147483648, 2147483647], got "
            "3000000000");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": -3000000000}})"),
            "params.json: icp.max_iterations: must be in [-2147483648, 2147483647], got "
            "-3000000000");
  EXPECT_EQ(error_of(R"({"icp": 30})"), "params.json: icp: expected an object, got number");
  EXPECT_EQ(error_of(R"({"icp": {"min_gate_mm": 1e999}})"),
            "params.json: icp.min_gate_mm: number 1e999 is out of range (byte 29)");
  EXPECT_EQ(error_of(R"({"icp": {"min_gate_mm": null}})"),
            "params.json: icp.min_gate_mm: expected a number, got null");
  EXPECT_EQ(error_of(R"({"noisy": {"slide": {"enabled": 1}}})"),
            "params.json: noisy.slide.enabled: expected true or false, got number");
  EXPECT_EQ(error_of(R"({"detector": {"seed": -1}})"),
            "params.json: detector.seed: expected a non-negative integer, got -1");
  EXPECT_EQ(error_of(R"({"max_depth_mm": [1600]})"),
            "params.json: max_depth_mm: expected a number, got array");
}

TEST(ParamsJson, MalformedTextIsRefused) {
  for (const char* text : {"", "{", "{\"icp\": {\"min_gate_mm\": NaN}}", "{'icp': 1}", "[1, 2]",
                           "3", "{\"icp\": {}} trailing"}) {
    const std::string e = error_of(text);
    EXPECT_EQ(e.rfind("params.json: ", 0), 0u) << e;
  }
  EXPECT_EQ(error_of("[1, 2]"), "params.json: (top level): expected an object, got array");
  EXPECT_EQ(error_of("{").rfind("params.json: invalid JSON at byte 2: ", 0), 0u) << error_of("{");
  const Result<pose::TrackerParams> missing = load_tracker_params("/nonexistent/params.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error(), "/nonexistent/params.json: cannot be read");
}

TEST(ParamsJson, PipelineParamsTakeTheTrackerAndTheDrfAnchorGroup) {
  const auto p = parse_pipeline_params(
      R"({"icp": {"max_iterations": 7}, "drf_anchor": {"moved_mm": 4.5, "confirm_frames": 3}})",
      "params.json");
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_EQ(p->pose.icp.max_iterations, 7);
  EXPECT_EQ(p->drf_anchor.moved_mm, 4.5);
  EXPECT_EQ(p->drf_anchor.confirm_frames, 3);
  EXPECT_EQ(p->drf_anchor.moved_deg, drf::AnchorCheckParams{}.moved_deg);
  const auto back = parse_pipeline_params(pipeline_params_json(*p), "back.json");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(pipeline_params_json(*back), pipeline_params_json(*p));
  const auto bad = parse_pipeline_params(R"({"drf_anchor": {"moved_mm": "x"}})", "params.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), "params.json: drf_anchor.moved_mm: expected a number, got string");
}

TEST(ParamsJson, TheBackgroundGroupIsTakenAndValuesItCannotRunWithAreRefusedByName) {
  const auto p = parse_pipeline_params(
      R"({"background": {"instrument_hold_ms": 250, "voxels": {"voxel_mm": 8, "min_hits": 4}}})",
      "params.json");
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_EQ(p->background.instrument_hold_ms, 250);
  EXPECT_EQ(p->background.voxels.voxel_mm, 8);
  EXPECT_EQ(p->background.voxels.min_hits, 4);
  EXPECT_EQ(p->background.learn_every, BackgroundConfig{}.learn_every);
  const auto back = parse_pipeline_params(pipeline_params_json(*p), "back.json");
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(back->background.instrument_hold_ms, 250);
  const std::pair<const char*, const char*> cases[] = {
      {R"({"background": {"learn_every": 0}})", "params.json: background.learn_every: below 1"},
      {R"({"background": {"voxels": {"voxel_mm": 0}}})",
       "params.json: background.voxels.voxel_mm: outside 1 ... 1000"},
      {R"({"background": {"voxels": {"count_window": 70000}}})",
       "params.json: background.voxels.count_window: outside 2 ... 65535"},
      {R"({"background": {"instrument_hold_ms": -1}})",
       "params.json: background.instrument_hold_ms: negative"},
      {R"({"background": {"min_foreground_share": 1.5}})",
       "params.json: background.min_foreground_share: outside 0 ... 1"},
      {R"({"background": {"hold_ms": 5}})",
       "params.json: background.hold_ms: unknown field (known: enabled, voxels, learn_every, "
       "min_learnt, instrument_margin_mm, instrument_hold_ms, min_foreground_share)"},
  };
  for (const auto& [text, error] : cases) {
    const auto bad = parse_pipeline_params(text, "params.json");
    ASSERT_FALSE(bad.ok()) << text;
    EXPECT_EQ(bad.error(), error);
  }
}

}  // namespace
}  // namespace tofnav::pipeline
