// `tofnav track` runs the pipeline: per frame its JSON line carries the reference DRF's pose
// (`reference_to_camera`) and, when the DRF and the impactor are both tracked,
// `impactor_to_reference` = reference_to_camera^-1 impactor_to_camera; its report gives the
// DRF's rotation and translation errors against the recording's truth. Runs the real binary on
// a short noise-free simulated recording (the wiring, not the sensor's accuracy: that is the
// drf and pose acceptance tests').
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "support/data.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;

Eigen::Matrix4d matrix(const nlohmann::json& j) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = j.at(static_cast<std::size_t>(i)).get<double>();
  return m;
}

TEST(TrackCommand, ReportsTheReferenceAndTheImpactorRelativeToIt) {
  const fs::path dir = test::scratch_dir("track");
  const std::string exe = TOFNAV_EXE;
  const fs::path rec = dir / "rec", lines = dir / "track.jsonl", report = dir / "report.json";
  const std::string simulate = exe + " simulate --scene handheld --preset azure-nfov --frames 8 " +
                               "--no-noise --no-color --seed 3 -o " + rec.string() +
                               " > /dev/null 2>&1";
  ASSERT_EQ(std::system(simulate.c_str()), 0) << simulate;
  const std::string track = exe + " track " + rec.string() + " --json " + lines.string() +
                            " --report " + report.string() + " 2> " + (dir / "err").string();
  ASSERT_EQ(std::system(track.c_str()), 0) << track;

  std::ifstream in(lines);
  std::string line;
  int frames = 0, reference_tracked = 0, both = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << line;
    ++frames;
    // The impactor fields of before, and the new ones.
    for (const char* key :
         {"index", "t_ms", "status", "impactor_to_camera", "axis_camera", "score",
          "reference_status", "reference_to_camera", "impactor_to_reference", "tools"})
      EXPECT_TRUE(j.contains(key)) << key << " missing in " << line;
    ASSERT_EQ(j["reference_to_camera"].size(), 16u);
    EXPECT_TRUE(j["tools"].contains("pelvic-drf"));
    const bool ref = j["reference_status"] == "tracking";
    reference_tracked += ref;
    if (ref && j["status"] == "tracking") {
      ++both;
      ASSERT_TRUE(j["impactor_to_reference"].is_array()) << line;
      const Eigen::Matrix4d expected =
          matrix(j["reference_to_camera"]).inverse() * matrix(j["impactor_to_camera"]);
      EXPECT_LT((matrix(j["impactor_to_reference"]) - expected).norm(), 1e-6);
    } else {
      EXPECT_TRUE(j["impactor_to_reference"].is_null()) << line;
    }
  }
  EXPECT_EQ(frames, 8);
  EXPECT_GE(reference_tracked, 6);  // the filter may hold back a frame or two at the start
  EXPECT_GE(both, 1);

  std::ifstream rin(report);
  const nlohmann::json r = nlohmann::json::parse(rin, nullptr, false);
  ASSERT_FALSE(r.is_discarded());
  ASSERT_TRUE(r.contains("reference_rotation_error_deg"));
  ASSERT_TRUE(r.contains("reference_translation_error_mm"));
  EXPECT_TRUE(r.contains("recognition_rate"));
  // Noise-free: the DRF well inside the azure-nfov figures (0.3 deg, 1 mm).
  EXPECT_LE(r["reference_rotation_error_deg"]["rms"].get<double>(), 0.3);
  EXPECT_LE(r["reference_translation_error_mm"]["rms"].get<double>(), 1.0);
  EXPECT_GE(r["reference_tracking_frames"].get<int>(), 6);
}

}  // namespace
}  // namespace tofnav::pipeline
