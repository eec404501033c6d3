// `tofnav calibrate ...` end to end: the binary run as a user would, its JSON read back.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "calib/rig_calibration.hpp"
#include "sim/tof_preset.hpp"
#include "support/data.hpp"

namespace tofnav::calib {
namespace {

struct CliRun {
  int code = 0;
  std::string out, err;
};

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

CliRun tofnav(const std::string& args, const std::filesystem::path& dir) {
  const std::string cmd = std::string(TOFNAV_CLI) + " " + args + " > " +
                          (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string();
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "out.txt");
  r.err = slurp(dir / "err.txt");
  return r;
}

void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

TEST(CalibrateCli, IntrinsicsOfOpenCvsLeftImages) {
  const auto dir = test::scratch_dir("cli");
  write(dir / "board.json", R"({"type": "chessboard", "cols": 9, "rows": 6, "square_mm": 25})");
  std::string images;
  for (const char* v :
       {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    images +=
        " " + test::data_file(std::string("opencv-stereo-chessboard/left") + v + ".jpg").string();
  }
  const CliRun r =
      tofnav("calibrate intrinsics --fix-aspect-ratio --board " + (dir / "board.json").string() +
                 images + " -o " + (dir / "left.json").string(),
             dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("RMS reprojection error"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(dir / "left.json"));
  EXPECT_NEAR(j["camera"]["fx"].get<double>(), 535.9157, 0.005 * 535.9157);
  EXPECT_NEAR(j["camera"]["cx"].get<double>(), 342.2832, 0.005 * 342.2832);
  EXPECT_EQ(j["views"].size(), 13u);
  EXPECT_LT(j["rms_px"].get<double>(), 0.4);
  EXPECT_EQ(j["camera"]["distortion"].size(), 5u);

  const CliRun help = tofnav("calibrate intrinsics --help", dir);
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--board"), std::string::npos);

  write(dir / "bad.json", R"({"type": "chessboard", "cols": 9, "rows": 6, "square_mm": "25"})");
  const CliRun bad = tofnav("calibrate intrinsics --board " + (dir / "bad.json").string() + images +
                                " -o " + (dir / "x.json").string(),
                            dir);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("bad.json: square_mm: expected a number"), std::string::npos) << bad.err;
}

// The simulated rig, through `tofnav simulate --scene calibration` and `tofnav calibrate rig`.
TEST(CalibrateCli, RigFromASimulatedCalibrationRecording) {
  const auto dir = test::scratch_dir("rig");
#ifdef TOFNAV_SANITIZED
  const int frames = 10;
#else
  const int frames = 20;
#endif
  const CliRun sim = tofnav(
      "simulate --scene calibration --preset azure-nfov --supersampling 1 "
      "--frames " +
          std::to_string(frames) + " -o " + (dir / "rec").string(),
      dir);
  ASSERT_EQ(sim.code, 0) << sim.err;
  write(dir / "board.json", R"({"type": "chessboard", "cols": 9, "rows": 6, "square_mm": 40})");
  // Issue 21: the --plot name reached gnuplot through a shell and its script, in quotes.
  const std::string plot = (dir / "x'; system \\\"touch owned\\\"; print '.png").string();
  const CliRun r = tofnav("calibrate rig " + (dir / "rec").string() + " --board " +
                              (dir / "board.json").string() + " --distance-correction -o " +
                              (dir / "rig.json").string() + " --plot \"" + plot + "\"",
                          dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string plot_file = (dir / "x'; system \"touch owned\"; print '.png").string();
  EXPECT_GT(std::filesystem::file_size(plot_file), 1000u) << r.err;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    EXPECT_NE(e.path().filename(), "owned") << e.path();
  EXPECT_FALSE(std::filesystem::exists("owned"));
  std::printf("%s", r.out.c_str());
  const auto rig = load_rig_calibration(dir / "rig.json");
  ASSERT_TRUE(rig.ok()) << rig.error();
  const auto truth = sim::preset("azure-nfov");
  ASSERT_TRUE(truth.ok());
  const auto within = [](const camera::PinholeCamera& c, const camera::PinholeCamera& t) {
    EXPECT_NEAR(c.fx, t.fx, 0.005 * t.fx);
    EXPECT_NEAR(c.fy, t.fy, 0.005 * t.fy);
    EXPECT_NEAR(c.cx, t.cx, 0.005 * t.cx);
    EXPECT_NEAR(c.cy, t.cy, 0.005 * t.cy);
  };
  within(rig->rig.depth, truth->depth);
  within(rig->rig.color, truth->color);
  const Eigen::Isometry3d e = truth->depth_to_color.inverse() * rig->rig.depth_to_color;
  const double dt =
      (rig->rig.depth_to_color.translation() - truth->depth_to_color.translation()).norm();
  const double dr = Eigen::AngleAxisd(e.linear()).angle() * 180 / 3.14159265358979;
  std::printf("cli rig: translation error %.3f mm, rotation error %.4f deg\n", dt, dr);
  EXPECT_LT(dt, 1.0);
  EXPECT_LT(dr, 0.1);
  ASSERT_FALSE(rig->distance.empty());
  const auto j = nlohmann::json::parse(slurp(dir / "rig.json"));
  const auto& d = j["report"]["distance"];
  EXPECT_LT(d["plane_mean_rms_after_mm"].get<double>(),
            d["plane_mean_rms_before_mm"].get<double>());
}

}  // namespace
}  // namespace tofnav::calib
