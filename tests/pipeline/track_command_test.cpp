// `tofnav track` runs the pipeline: per frame its JSON line carries the reference DRF's pose
// (`reference_to_camera`) and, when the DRF and the impactor are both tracked,
// `impactor_to_reference` = reference_to_camera^-1 impactor_to_camera; its report gives the
// DRF's rotation and translation errors against the recording's truth. Runs the real binary on
// a short noise-free simulated recording (the wiring, not the sensor's accuracy: that is the
// drf and pose acceptance tests').
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "support/command.hpp"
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
  bool previous_tracking = false;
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
    // Why an unverified pose was not taken; nothing to say for a tracked or lost one.
    ASSERT_TRUE(j.contains("rejected")) << line;
    EXPECT_EQ(j["rejected"] == "", j["status"] != "unverified") << line;
    // Confirmed only when tracking and so was the frame before (a first acquisition is not;
    // nor is a pose turned further than a hand turns it in a frame: this short recording
    // runs the whole handheld path in 8 frames).
    ASSERT_TRUE(j.contains("confirmed")) << line;
    const bool tracking = j["status"] == "tracking";
    EXPECT_TRUE(!j["confirmed"].get<bool>() || (tracking && previous_tracking)) << line;
    previous_tracking = tracking;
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

// Issue 21: track exited 0 when every frame was damaged (nothing tracked, nothing said by the
// exit code).
TEST(TrackCommand, ExitsNonZeroWhenNoFrameCouldBeRead) {
  const fs::path dir = test::scratch_dir("track");
  const std::string exe = TOFNAV_EXE;
  const fs::path rec = dir / "rec";
  const std::string simulate = exe + " simulate --scene handheld --preset pmd-224 --frames 3 " +
                               "--no-noise --no-color --seed 3 -o " + rec.string() +
                               " > /dev/null 2>&1";
  ASSERT_EQ(std::system(simulate.c_str()), 0) << simulate;
  int damaged = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(rec)) {
    if (e.path().parent_path().filename() != "depth") continue;
    std::ofstream(e.path(), std::ios::trunc) << "not a png";
    ++damaged;
  }
  ASSERT_EQ(damaged, 3);
  const std::string track =
      exe + " track " + rec.string() + " > /dev/null 2> " + (dir / "err").string();
  const int status = std::system(track.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  std::ifstream err(dir / "err");
  const std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("no frame could be read (3 damaged)"), std::string::npos) << text;
}

// `track --calibration RIG.json`: calibrate the distance error as docs/calibration.md says
// (two sweeps of the calibration scene, `calibrate distance`, here from the board's true pose
// to keep the test short), then track a noisy lab recording at 400 mm with and without it.
// The simulated offset and wiggling (+1.5 mm, 2 mm amplitude) move the cup centre by about
// 2.6 mm; corrected it is within about 0.7 mm (the pose acceptance tests give the figures).
double centre_rms(const fs::path& report) {
  std::ifstream in(report);
  const nlohmann::json r = nlohmann::json::parse(in, nullptr, false);
  if (r.is_discarded()) return -1;
  return r["position_error_mm"]["rms"].get<double>();
}

TEST(TrackCommand, CalibrationCorrectsTheDepth) {
  const fs::path dir = test::scratch_dir("track-calibration");
  const std::string exe = TOFNAV_EXE, q = " > /dev/null 2>&1";
  const std::string lab = (dir / "lab").string(), near = (dir / "near").string(),
                    far = (dir / "far").string(), rig = (dir / "rig.json").string();
  for (const std::string& c :
       {exe + " simulate --scene lab --distance 400 --frames 6 --no-color -o " + lab,
        exe + " simulate --scene calibration --distance 420 --frames 8 --no-color --seed 2 -o " +
            near,
        exe + " simulate --scene calibration --distance 800 --frames 8 --no-color --seed 3 -o " +
            far,
        exe + " calibrate distance " + near + " " + far + " --truth board -o " + rig}) {
    ASSERT_EQ(std::system((c + q).c_str()), 0) << c;
  }
  const fs::path raw = dir / "raw.json", corrected = dir / "corrected.json";
  const std::string track = exe + " track " + lab + " --report ";
  ASSERT_EQ(std::system((track + raw.string() + q).c_str()), 0);
  ASSERT_EQ(std::system((track + corrected.string() + " --calibration " + rig + q).c_str()), 0);
  const double before = centre_rms(raw), after = centre_rms(corrected);
  std::printf("lab azure-nfov 400, 6 frames: centre RMS %.3f mm raw, %.3f mm corrected\n", before,
              after);
  EXPECT_GT(before, 1.5);
  EXPECT_LT(after, 1.0);

  // A calibration of another rig (its depth camera of another size) is refused, naming both.
  const std::string pmd = (dir / "pmd").string(), pmd_rig = (dir / "pmd.json").string();
  ASSERT_EQ(std::system((exe + " simulate --scene calibration --preset pmd-224 --frames 2 " +
                         "--no-color -o " + pmd + q)
                            .c_str()),
            0);
  ASSERT_EQ(std::system(
                (exe + " calibrate distance " + pmd + " --truth board -o " + pmd_rig + q).c_str()),
            0);
  const test::CommandRun bad = test::run_command(track + (dir / "bad.json").string() +
                                                 " --calibration " + pmd_rig + " 2>&1");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.out.find("640x576"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("224x172"), std::string::npos) << bad.out;
  const test::CommandRun missing =
      test::run_command(track + (dir / "bad.json").string() + " --calibration " +
                        (dir / "none.json").string() + " 2>&1");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.out.find("none.json"), std::string::npos) << missing.out;
}

}  // namespace
}  // namespace tofnav::pipeline
