// The pelvis atlas subject of the surgical scenes (SceneRequest::atlas_subject): another
// subject is another pelvis (its landmarks are that subject's own vertices, checked against
// the VTK file read here), the default is subject 2 byte for byte, and a subject without files
// is an error naming the missing file.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/simulator.hpp"
#include "support/data.hpp"

namespace tofnav::sim::test {
namespace {

SceneRequest phantom(int subject) {
  SceneRequest req;
  req.scene = "phantom";
  req.frames = 1;
  req.supersampling = 1;
  req.color = false;
  req.data_dir = tofnav::test::data_dir();
  req.atlas_subject = subject;
  return req;
}

/// The POINTS of a legacy ASCII VTK file, read here independently of sim::load_pelvis.
std::vector<Eigen::Vector3d> vtk_points(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string word;
  while (in >> word && word != "POINTS") {
  }
  int n = 0;
  in >> n >> word;
  std::vector<Eigen::Vector3d> points(static_cast<std::size_t>(n));
  for (auto& p : points) in >> p.x() >> p.y() >> p.z();
  return points;
}

/// Distance between the ASIS as the scene's metadata gives them (pelvic frame, mm).
double inter_asis_mm(const nlohmann::json& meta) {
  const auto& l = meta["landmarks_pelvis_mm"];
  Eigen::Vector3d r, a;
  for (int k = 0; k < 3; ++k) r[k] = l["asis_right"][k], a[k] = l["asis_left"][k];
  return (r - a).norm();
}

TEST(AtlasSubject, TwoSubjectsGiveTwoPelvesWithTheirOwnLandmarks) {
  double widths[2] = {0, 0};
  int index = 0;
  for (int subject : {2, 8}) {
    auto source = make_simulated_source(phantom(subject));
    ASSERT_TRUE(source) << source.error();
    const auto meta = nlohmann::json::parse((*source)->metadata_json());
    EXPECT_EQ(meta["landmark_vertices"]["mesh"].get<std::string>().rfind(
                  "pelvis-atlas-jhu subject " + std::to_string(subject) + ":", 0),
              0u);
    // Vertices: right hip bone first, then the left one. The ASIS distance is rigid-invariant,
    // so the subject's raw CT coordinates must give the metadata's distance.
    const std::string n = std::to_string(subject);
    const auto dir = tofnav::test::data_dir() / "pelvis-atlas-jhu";
    const auto right = vtk_points(dir / "right" / ("RightHip" + n + "_cpd.vtk"));
    const auto left = vtk_points(dir / "left" / ("LeftHip" + n + "_cpd.vtk"));
    const auto ar = meta["landmark_vertices"]["asis_right"].get<std::size_t>();
    const auto al = meta["landmark_vertices"]["asis_left"].get<std::size_t>() - right.size();
    ASSERT_LT(ar, right.size());
    ASSERT_LT(al, left.size());
    widths[index] = inter_asis_mm(meta);
    EXPECT_NEAR(widths[index], (right[ar] - left[al]).norm(), 1e-3) << "subject " << subject;
    ++index;
  }
  // Subject 8 is a smaller pelvis than subject 2 (inter-ASIS about 188 vs 257 mm).
  EXPECT_GT(std::abs(widths[0] - widths[1]), 20.0);
}

/// The image's bytes (NaN pixels compare equal to themselves this way).
std::string bytes(const ImageF& image) {
  return {reinterpret_cast<const char*>(image.pixels.data()), image.pixels.size() * sizeof(float)};
}

TEST(AtlasSubject, TheDefaultIsSubjectTwoByteForByte) {
  SceneRequest by_default = phantom(2);
  by_default.atlas_subject = SceneRequest{}.atlas_subject;
  EXPECT_EQ(by_default.atlas_subject, 2);
  by_default.scene = "thr";  // the scene whose pelvis was subject 2 before the choice existed
  SceneRequest two = by_default, five = by_default;
  two.atlas_subject = 2;
  five.atlas_subject = 5;
  auto a = make_simulated_source(by_default), b = make_simulated_source(two),
       c = make_simulated_source(five);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ((*a)->metadata_json(), (*b)->metadata_json());
  EXPECT_NE((*a)->metadata_json(), (*c)->metadata_json());
  const RenderedFrame fa = (*a)->render(0), fb = (*b)->render(0), fc = (*c)->render(0);
  EXPECT_TRUE(bytes(fa.tof.depth_mm) == bytes(fb.tof.depth_mm));
  EXPECT_FALSE(bytes(fa.tof.depth_mm) == bytes(fc.tof.depth_mm));
}

TEST(AtlasSubject, ASubjectWithoutFilesIsAnErrorNamingTheMissingFile) {
  auto source = make_simulated_source(phantom(7));  // atlas ID 7 is not in shared/data
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().find("RightHip7_cpd.vtk"), std::string::npos) << source.error();
}

}  // namespace
}  // namespace tofnav::sim::test
