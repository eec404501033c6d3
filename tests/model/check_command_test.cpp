// `tofnav model check` as a user meets it: --help, the report and --json on stdout, -o, and a
// message with exit code 1 for every file it cannot take (empty, NaN vertices, only degenerate
// faces, a header with huge counts, a size no unit makes plausible).
#include <filesystem>
#include <fstream>
#include <limits>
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

test::CommandRun check(const std::string& args, bool with_stderr = true) {
  return test::run_command(std::string(TOFNAV_EXE) + " model check " + args +
                           (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

TEST(ModelCheckCommand, HelpNamesEveryOption) {
  const auto r = check("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"MESH", "-o", "--model-units", "--axis", "--cup-centre", "--json"})
    EXPECT_NE(r.out.find(option), std::string::npos) << option << "\n" << r.out;
  const auto bare = test::run_command(std::string(TOFNAV_EXE) + " model 2>&1");
  EXPECT_NE(bare.exit_code, 0);
  EXPECT_NE(bare.out.find("subcommand is required"), std::string::npos) << bare.out;
  const auto model = test::run_command(std::string(TOFNAV_EXE) + " model --help 2>&1");
  EXPECT_EQ(model.exit_code, 0);
  EXPECT_NE(model.out.find("check"), std::string::npos) << model.out;
}

TEST(ModelCheckCommand, JsonGoesToStdoutAloneAndOWritesTheCorrectedMesh) {
  const fs::path dir = test::scratch_dir("json");
  const fs::path in = dir / "off.ply", out = dir / "fixed.ply";
  ASSERT_TRUE(
      io::write_ply(in, test::inward(test::moved(sim::impactor_mesh(), test::off_centre_pose()))));
  const auto r = check(in.string() + " --json -o " + out.string(), false);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // nothing else on stdout
  EXPECT_EQ(j.at("winding").at("reversed").get<int>(), 4480);
  EXPECT_NEAR(j.at("centre_offset_mm").get<double>(), test::off_centre_pose().translation().norm(),
              0.01);
  EXPECT_FALSE(j.at("frame_ok").get<bool>());
  EXPECT_TRUE(j.at("frame_moved").get<bool>());
  EXPECT_EQ(j.at("written").get<std::string>(), out.string());
  const auto again = check(out.string() + " --json", false);
  ASSERT_EQ(again.exit_code, 0);
  const nlohmann::json k = nlohmann::json::parse(again.out);
  EXPECT_TRUE(k.at("frame_ok").get<bool>());
  EXPECT_EQ(k.at("winding").at("reversed").get<int>(), 0);
}

TEST(ModelCheckCommand, FilesItCannotTakeExitOneWithAMessage) {
  const fs::path dir = test::scratch_dir("hostile");
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
      "float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  struct Case {
    std::string file, says;
  };
  const Case cases[] = {
      {write("empty.ply", ""), "empty.ply"},
      {write("nan.ply", header + "nan 0 0\n0 nan 0\n0 0 nan\n3 0 1 2\n"),
       "none of the 1 triangles"},
      {write("flat.ply", header + "0 0 0\n100 0 0\n200 0 0\n3 0 1 2\n"), "of zero area"},
      {write("huge.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
             "property float y\nproperty float z\nend_header\n" +
                 std::string(24, '\0')),
       "huge.ply"},
      {write("tiny.ply", header + "0 0 0\n0.001 0 0\n0 0.001 0\n3 0 1 2\n"), "implausible"},
      {write("points.ply",
             "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
             "property float z\nend_header\n0 0 0\n"),
       "no triangles"},
  };
  for (const Case& c : cases) {
    const auto r = check(c.file);
    EXPECT_EQ(r.exit_code, 1) << c.file << ": " << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.file << ": " << r.out;
  }
  const auto no_file = check((dir / "missing.stl").string());
  EXPECT_EQ(no_file.exit_code, 1);
  EXPECT_NE(no_file.out.find("missing.stl"), std::string::npos) << no_file.out;
  const fs::path good = dir / "good.ply";
  ASSERT_TRUE(io::write_ply(good, sim::impactor_mesh()));
  const auto stl_out = check(good.string() + " -o " + (dir / "x.stl").string());
  EXPECT_EQ(stl_out.exit_code, 1);
  EXPECT_NE(stl_out.out.find("only .ply"), std::string::npos) << stl_out.out;
  const auto bad_units = check(good.string() + " --model-units cm");
  EXPECT_NE(bad_units.exit_code, 0);
  EXPECT_NE(bad_units.out.find("--model-units"), std::string::npos) << bad_units.out;
  const auto bad_axis = check(good.string() + " --axis 1,2");
  EXPECT_NE(bad_axis.exit_code, 0);
  EXPECT_NE(bad_axis.out.find("--axis"), std::string::npos) << bad_axis.out;
}

}  // namespace
}  // namespace tofnav::model
