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
  EXPECT_EQ(error_of(R"({"icp": {"max_iterationz": 3}})"),
            "params.json: unknown key 'icp.max_iterationz'");
  EXPECT_EQ(error_of(R"({"icpp": {}})"), "params.json: unknown key 'icpp'");
  EXPECT_EQ(error_of(R"({"noisy": {"confirm": {"frame": 2}}})"),
            "params.json: unknown key 'noisy.confirm.frame'");
  // Deleted switches are unknown too.
  EXPECT_EQ(error_of(R"({"slide_search_tracked": true})"),
            "params.json: unknown key 'slide_search_tracked'");
}

TEST(ParamsJson, WrongTypesAndNumbersThatAreNotFiniteAreRefused) {
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": "30"}})"),
            "params.json: 'icp.max_iterations' must be an integer");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 2.5}})"),
            "params.json: 'icp.max_iterations' must be an integer");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 1e20}})"),
            "params.json: 'icp.max_iterations' must be an integer");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 100000000000000000000}})"),
            "params.json: 'icp.max_iterations' must be an integer");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": 3000000000}})"),
            "params.json: 'icp.max_iterations' is out of range");
  EXPECT_EQ(error_of(R"({"icp": {"max_iterations": -3000000000}})"),
            "params.json: 'icp.max_iterations' is out of range");
  EXPECT_EQ(error_of(R"({"icp": 30})"), "params.json: 'icp' must be an object");
  EXPECT_EQ(error_of(R"({"icp": {"min_gate_mm": 1e999}})"),
            "params.json: not JSON: number overflow parsing '1e999'");
  EXPECT_EQ(error_of(R"({"icp": {"min_gate_mm": null}})"),
            "params.json: 'icp.min_gate_mm' must be a number");
  EXPECT_EQ(error_of(R"({"noisy": {"slide": {"enabled": 1}}})"),
            "params.json: 'noisy.slide.enabled' must be true or false");
  EXPECT_EQ(error_of(R"({"detector": {"seed": -1}})"),
            "params.json: 'detector.seed' must be a non-negative integer");
  EXPECT_EQ(error_of(R"({"max_depth_mm": [1600]})"),
            "params.json: 'max_depth_mm' must be a number");
}

TEST(ParamsJson, MalformedTextIsRefused) {
  for (const char* text : {"", "{", "{\"icp\": {\"min_gate_mm\": NaN}}", "{'icp': 1}", "[1, 2]",
                           "3", "{\"icp\": {}} trailing"}) {
    const std::string e = error_of(text);
    EXPECT_EQ(e.rfind("params.json: ", 0), 0u) << e;
  }
  EXPECT_EQ(error_of("[1, 2]"), "params.json: must be a JSON object");
  EXPECT_EQ(error_of("{").rfind("params.json: not JSON: parse error at line 1, column 2", 0), 0u)
      << error_of("{");
  const Result<pose::TrackerParams> missing = load_tracker_params("/nonexistent/params.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error(), "/nonexistent/params.json: cannot be read");
}

}  // namespace
}  // namespace tofnav::pipeline
