// Issue 24 acceptance, the .mkv part: a simulated recording (azure-nfov, the Azure Kinect's
// NFOV unbinned depth mode) written as an Azure Kinect .mkv with libavformat, in the vendors'
// layout with the real Azure Kinect calibration of shared/data attached, gives the same frames
// as its folder and the same `track` and `navigate` results, timings aside.
//
// The folder's timestamps are rounded to whole ms first (libavformat's Matroska muxer keeps ms;
// sensor_tests AzureMkv.TimestampsAreRounded... covers the rounding). Both runs take the folder's
// rig through --calibration: the attached calibration is another device's, so the mkv's own
// camera (checked in sensor_tests) is not the simulator's.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/rig_calibration.hpp"
#include "sensor/mkv_source.hpp"
#include "sensor/recording.hpp"
#include "support/data.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
const std::string kExe = TOFNAV_EXE;

Status copy_with_whole_ms(const fs::path& from, const fs::path& to) {
  auto in = sensor::open_recording(from);
  if (!in) return in.take_error();
  auto out = sensor::RecordingWriter::create(to, (*in)->info(), {.overwrite = true});
  if (!out) return out.take_error();
  while (auto f = (*in)->next()) {
    if (!*f) return f->take_error();
    sensor::Frame frame = std::move(f->value());
    frame.t_ms = std::round(frame.t_ms);
    if (auto s = out->write(frame); !s) return s;
  }
  return out->finish();
}

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

/// Drops what depends on the machine's speed: "ms" and "*_ms" fields (not t_ms), at any depth.
json without_timings(json j) {
  if (j.is_object()) {
    json out = json::object();
    for (auto& [k, v] : j.items())
      if (k != "ms" && (k == "t_ms" || !ends_with(k, "_ms"))) out[k] = without_timings(v);
    return out;
  }
  if (j.is_array())
    for (auto& v : j) v = without_timings(v);
  return j;
}

/// Fields only a recording with ground truth has (the .mkv has none): the truth itself and the
/// errors and visibility measured against it.
bool is_truth_field(const std::string& k) {
  return k == "truth" || ends_with(k, "_visible") || k.find("_error_") != std::string::npos;
}

/// The mkv's line is the folder's without its truth fields.
void expect_same_results(const json& folder, const json& mkv, std::size_t frame) {
  json expected = json::object();
  for (auto& [k, v] : folder.items())
    if (!is_truth_field(k)) expected[k] = v;
  EXPECT_EQ(mkv, expected) << "frame " << frame;
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const json j = json::parse(text.substr(at, end - at), nullptr, false);
    if (j.is_object() && j.contains("index")) out.push_back(without_timings(j));
    at = end + 1;
  }
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class MkvReplay : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratch_dir("mkv-replay");
    const fs::path raw = dir_ / "raw";
    const std::string simulate = kExe +
                                 " simulate --scene thr --preset azure-nfov --frames 40 "
                                 "--supersampling 1 --no-color -o " +
                                 raw.string() + " > /dev/null 2>&1";
    if (std::system(simulate.c_str()) != 0) {
      setup_error_ = "cannot simulate: " + simulate;
      return;
    }
    if (auto s = copy_with_whole_ms(raw, folder()); !s) {
      setup_error_ = s.error();
      return;
    }
    auto source = sensor::open_recording(folder());
    if (!source) {
      setup_error_ = source.error();
      return;
    }
    sensor::MkvWriteOptions options;
    options.calibration = test::data_file("azure-kinect-depth-ir-frames/TestCalibration.json");
    auto written = sensor::write_azure_mkv(**source, mkv(), options);
    if (!written) {
      setup_error_ = written.error();
      return;
    }
    calib::RigCalibration rig;
    rig.rig = (*source)->info().rig;
    if (auto s = calib::save_rig_calibration(rig_file(), rig); !s) setup_error_ = s.error();
  }
  void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << setup_error_; }

  static fs::path folder() { return dir_ / "folder"; }
  static fs::path mkv() { return dir_ / "thr.mkv"; }
  static fs::path rig_file() { return dir_ / "rig.json"; }
  /// `tofnav ARGS` on the folder and on the mkv (in place of @; # becomes 0 and 1), their
  /// per-frame lines.
  static std::pair<std::vector<json>, std::vector<json>> both(const std::string& command,
                                                              const std::string& tag) {
    std::vector<json> out[2];
    const fs::path inputs[2] = {folder(), mkv()};
    for (int i = 0; i < 2; ++i) {
      std::string c = command;
      c.replace(c.find('@'), 1, inputs[i].string());
      if (const auto hash = c.find('#'); hash != std::string::npos)
        c.replace(hash, 1, std::to_string(i));
      const fs::path lines = dir_ / (tag + std::to_string(i) + ".out");
      const std::string run = kExe + " " + c + " > " + lines.string() + " 2> " +
                              (dir_ / (tag + std::to_string(i) + ".err")).string();
      (void)std::system(run.c_str());  // navigate exits 1: the recording ends before navigation
      out[i] = json_lines(slurp(lines));
    }
    return {out[0], out[1]};
  }

  static fs::path dir_;
  static std::string setup_error_;
};
fs::path MkvReplay::dir_;
std::string MkvReplay::setup_error_;

TEST_F(MkvReplay, FrameCountTimestampsAndPixelsAreTheFolders) {
  auto a = sensor::open_source(folder());
  auto b = sensor::open_source(mkv());
  ASSERT_TRUE(a) << a.error();
  ASSERT_TRUE(b) << b.error();
  int n = 0;
  for (;; ++n) {
    auto fa = (*a)->next();
    auto fb = (*b)->next();
    ASSERT_EQ(fa.has_value(), fb.has_value()) << "frame " << n;
    if (!fa) break;
    ASSERT_TRUE(*fa && *fb) << fa->error() << fb->error();
    EXPECT_EQ((*fb)->index, (*fa)->index);
    EXPECT_EQ((*fb)->t_ms, (*fa)->t_ms);
    EXPECT_TRUE((*fb)->depth == (*fa)->depth) << "frame " << n;
    EXPECT_TRUE((*fb)->amplitude == (*fa)->amplitude) << "frame " << n;
  }
  EXPECT_EQ(n, 40);
}

TEST_F(MkvReplay, TrackGivesTheFoldersResults) {
#ifdef TOFNAV_SANITIZED
  GTEST_SKIP() << "two whole runs of the binary, minutes under the sanitizers; the reader's own "
                  "tests run there";
#endif
  const std::string model = (folder() / "models" / "impactor.ply").string();
  const auto [a, b] = both(
      "track @ --calibration " + rig_file().string() + " --model " + model + " --json /dev/stdout",
      "track");
  ASSERT_EQ(a.size(), 40u);
  ASSERT_EQ(b.size(), a.size());
  int tracked = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    expect_same_results(a[i], b[i], i);
    tracked += a[i]["status"] == "tracking";
  }
  EXPECT_GT(tracked, 0) << "the comparison says something only when something is tracked";
}

TEST_F(MkvReplay, NavigateGivesTheFoldersResults) {
#ifdef TOFNAV_SANITIZED
  GTEST_SKIP() << "two whole runs of the binary, minutes under the sanitizers; the reader's own "
                  "tests run there";
#endif
  const std::string model = (folder() / "models" / "impactor.ply").string();
  const auto [a, b] =
      both("navigate @ --json --side right --calibration " + rig_file().string() + " --model " +
               model + " --session " + (dir_ / "nav").string() + "-#.db",
           "navigate");
  ASSERT_EQ(a.size(), 40u);
  ASSERT_EQ(b.size(), a.size());
  int tracked = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    expect_same_results(a[i], b[i], i);
    tracked += a[i]["impactor_status"] == "tracking";
  }
  EXPECT_GT(tracked, 0);
}

}  // namespace
}  // namespace tofnav::pipeline
