// `tofnav inspect` end to end: runs the binary and checks its output and exit code.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "header_counts.hpp"
#include "support/command.hpp"
#include "support/data.hpp"

namespace tofnav {
namespace {

using ::testing::HasSubstr;

using test::CommandRun;

CommandRun run_inspect(const std::string& args) {
  return test::run_command(std::string(TOFNAV_EXE) + " inspect " + args + " 2>&1");
}

TEST(Inspect, JsonCountsMatchTheHeaders) {
  const auto scene = test::data_file("pcl-milk-recognition/milk_cartoon_all_small_clorox.pcd");
  const auto model = test::data_file("uwa-parasaurolophus-model/parasaurolophus_6700.ply");
  const auto pelvis = test::data_file("pelvis-atlas-jhu/left/LeftHip2_cpd.vtk");
  const CommandRun r =
      run_inspect("--json " + scene.string() + " " + model.string() + " " + pelvis.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<nlohmann::json> objects;
  while (std::getline(lines, line)) objects.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(objects.size(), 3u);
  const auto& s = objects[0];
  EXPECT_EQ(s["file"], scene.string());
  EXPECT_EQ(s["vertices"], std::stoull(test::pcd_header_values(scene).at("POINTS")));
  EXPECT_EQ(s["organized_width"], 640);
  EXPECT_EQ(s["organized_height"], 480);
  EXPECT_EQ(s["nan_points"], 307200 - 241407);  // PROVENANCE.md: 241407 finite
  EXPECT_EQ(s["colors"], true);
  EXPECT_EQ(s["pcd"]["data"], "binary_compressed");
  EXPECT_EQ(s["bbox_min"].size(), 3u);
  const auto& m = objects[1];
  EXPECT_EQ(m["vertices"], test::ply_element_counts(model).at("vertex"));
  EXPECT_EQ(m["faces"], test::ply_element_counts(model).at("face"));
  EXPECT_EQ(m["normals"], true);
  // PROVENANCE.md: extent about 230 x 263 x 103 mm, centroid near z = -631.
  const double dx = m["bbox_max"][0].get<double>() - m["bbox_min"][0].get<double>();
  EXPECT_NEAR(dx, 230, 5);
  EXPECT_NEAR(m["centroid"][2].get<double>(), -631, 10);
  EXPECT_EQ(objects[2]["vertices"], 5000);
  EXPECT_EQ(objects[2]["faces"], 9996);
}

TEST(Inspect, TextNamesCountsAndBox) {
  const auto bun = test::data_file("pcl-milk-recognition/bun0.pcd");
  const CommandRun r = run_inspect(bun.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(
      r.out,
      HasSubstr("397 vertices, 0 faces, normals: yes, colours: no, unorganised, 0 NaN points"));
  EXPECT_THAT(r.out, HasSubstr("bbox min ("));
  EXPECT_THAT(r.out, HasSubstr("centroid ("));
}

TEST(Inspect, BadFilesNameFileAndProblemAndExitOne) {
  const auto dir = test::scratch_dir("inspect");
  const auto bad = dir / "bad.ply";
  std::FILE* f = std::fopen(bad.string().c_str(), "wb");
  ASSERT_TRUE(f);
  std::fputs("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n", f);
  std::fclose(f);
  const auto good = test::data_file("pcl-milk-recognition/bun4.pcd");
  const CommandRun r =
      run_inspect(bad.string() + " " + good.string() + " " + (dir / "missing.stl").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.out, HasSubstr(bad.string() + ": line 3: element vertex has no property 'y'"));
  EXPECT_THAT(r.out, HasSubstr("missing.stl: no such file"));
  EXPECT_THAT(r.out, HasSubstr("361 vertices"));  // the good file is still reported
  EXPECT_THAT(r.out, HasSubstr("2 of 3 files could not be read"));
}

TEST(Inspect, HelpListsTheFlag) {
  const CommandRun r = run_inspect("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--json"));
}

}  // namespace
}  // namespace tofnav
