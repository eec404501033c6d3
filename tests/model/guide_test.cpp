// docs/guide-own-instrument.md, followed verbatim: every ```sh block of the guide runs, in
// order, in one shell (set -euo pipefail) in a fresh folder holding the guide's
// `my-impactor.ply` — here the built-in impactor made wrong the ways a user's comes: in
// metres, wound inward, tilted and off-centre — with the built tofnav first on PATH.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/mesh_io.hpp"
#include "sim/impactor.hpp"
#include "support/command.hpp"
#include "support/data.hpp"
#include "variants.hpp"

namespace tofnav::model {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The guide's ```sh blocks, joined.
std::string shell_blocks(const std::string& markdown) {
  std::string out;
  std::size_t at = 0;
  while ((at = markdown.find("```sh\n", at)) != std::string::npos) {
    at += 6;
    const std::size_t end = markdown.find("```", at);
    if (end == std::string::npos) break;
    out += markdown.substr(at, end - at);
    at = end + 3;
  }
  return out;
}

TEST(GuideOwnInstrument, ItsCommandsRunAsWrittenOnAMisMadeMesh) {
  const fs::path dir = test::scratch_dir("guide");
  const std::string script = shell_blocks(read(TOFNAV_GUIDE));
  ASSERT_NE(script.find("tofnav model check"), std::string::npos);
  ASSERT_NE(script.find("tofnav track"), std::string::npos);
  const geometry::Mesh mesh =
      test::scaled(test::inward(test::moved(sim::impactor_mesh(), test::tilted_pose())), 0.001);
  ASSERT_TRUE(io::write_ply(dir / "my-impactor.ply", mesh));
  fs::create_directories(dir / "bin");
  fs::create_symlink(TOFNAV_EXE, dir / "bin" / "tofnav");
  std::ofstream(dir / "guide.sh") << "set -euo pipefail\nexport PATH=\"" << (dir / "bin").string()
                                  << ":$PATH\"\ncd \"" << dir.string() << "\"\n"
                                  << script;
  const test::CommandRun run = test::run_command("bash " + (dir / "guide.sh").string() + " 2>&1");
  ASSERT_EQ(run.exit_code, 0) << script << "\n---\n" << run.out;
  // What the guide says the steps give.
  EXPECT_NE(run.out.find("units: m, guessed from the size"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("winding: 4480 of 4480 faces reversed"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("frame: off in the file"), std::string::npos) << run.out;
  const nlohmann::json check = nlohmann::json::parse(read(dir / "check.json"));
  EXPECT_TRUE(check.at("frame_ok").get<bool>());
  EXPECT_EQ(check.at("winding").at("reversed").get<int>(), 0);
  EXPECT_EQ(check.at("units").at("unit").get<std::string>(), "mm");
  EXPECT_NEAR(check.at("cup").at("radius_mm").get<double>(), 26.0, 0.01);
  const nlohmann::json by_hand = nlohmann::json::parse(read(dir / "check-by-hand.json"));
  EXPECT_LT(by_hand.at("centre_offset_mm").get<double>(), 0.05);
  EXPECT_LT(by_hand.at("axis_angle_deg").get<double>(), 0.05);
  for (const char* report : {"report.json", "report-direct.json"}) {
    const nlohmann::json r = nlohmann::json::parse(read(dir / report));
    EXPECT_GE(r.at("recognition_rate").get<double>(), 0.9) << report;
    EXPECT_LT(r.at("axis_error_deg").at("rms").get<double>(), 1.0) << report;
    EXPECT_LT(r.at("position_error_mm").at("rms").get<double>(), 2.0) << report;
  }
}

}  // namespace
}  // namespace tofnav::model
