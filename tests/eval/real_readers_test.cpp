// The readers of the published references the `real` experiment compares with
// (eval/real/plus_config.hpp, eval/real/opencv_yml.hpp), on files made here: a well-formed one
// read back exactly, and hostile ones refused with the file and what is wrong named.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "eval/real/opencv_yml.hpp"
#include "eval/real/plus_config.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

fs::path write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "tofnav-real-readers";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

const char* kTransform =
    "<PlusConfiguration><Transform From=\"Phantom\" To=\"Reference\" "
    "Matrix=\"1 0 0 10  0 1 0 -20  0 0 1 30.5  0 0 0 1\" Error=\"0.25\" Date=\"x\"/>"
    "</PlusConfiguration>";

TEST(RealReaders, APlusTransformIsReadExactly) {
  const auto t = plus_transform(write("t.xml", kTransform), "Phantom", "Reference");
  ASSERT_TRUE(t) << t.error();
  EXPECT_EQ(t->from_to_to.translation(), Eigen::Vector3d(10, -20, 30.5));
  EXPECT_TRUE(t->from_to_to.linear().isIdentity());
  EXPECT_EQ(t->error, 0.25);
}

TEST(RealReaders, AHostilePlusFileIsRefusedNamingTheFileAndTheProblem) {
  struct Case {
    std::string text, says;
  };
  const Case cases[] = {
      {"", "no <Transform"},
      {"<Transform From=\"Phantom\" To=\"Reference\" Matrix=\"1 0 0\" Error=\"1\"/>",
       "not 16 numbers"},
      {"<Transform From=\"Phantom\" To=\"Reference\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\"/>",
       "without Matrix or Error"},
      {"<Transform From=\"Phantom\" To=\"Reference\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\" "
       "Error=\"nan\"/>",
       "Error not one"},
      {"<Transform From=\"Phantom\" To=\"Reference\" Matrix=\"1e999 0 0 0 0 1 0 0 0 0 1 0 0 0 0 "
       "1\" Error=\"1\"/>",
       "not 16 numbers"},
      {"<Transform From=\"Phantom\" To=\"Reference\" Matrix=\"", "without Matrix or Error"},
  };
  for (const Case& c : cases) {
    const fs::path p = write("bad.xml", c.text);
    const auto t = plus_transform(p, "Phantom", "Reference");
    ASSERT_FALSE(t) << c.text;
    EXPECT_NE(t.error().find(p.string()), std::string::npos) << t.error();
    EXPECT_NE(t.error().find(c.says), std::string::npos) << t.error();
  }
  EXPECT_FALSE(plus_transform(write("none", "").parent_path() / "absent.xml", "a", "b"));
}

TEST(RealReaders, PlusLandmarksAreReadInOrderAndHostileOnesRefused) {
  const auto ok = plus_landmarks(
      write("l.xml",
            "<Landmarks><Landmark Name=\"a\" Position=\"1 2 3\"/><Landmark Position=\"4 5 "
            "6\"/><Landmark Position=\"7 8 9\"/></Landmarks>"));
  ASSERT_TRUE(ok) << ok.error();
  ASSERT_EQ(ok->size(), 3u);
  EXPECT_EQ((*ok)[2], Eigen::Vector3d(7, 8, 9));
  for (const std::string& text :
       {std::string("</Landmarks><Landmarks>"), std::string("<Landmarks></Landmarks>"),
        std::string("<Landmarks><Landmark Position=\"1 2\"/></Landmarks>"),
        std::string("<Landmarks><Landmark Position=\"1 2 3\"/><Landmark Position=\"1 2 3\"/>"
                    "</Landmarks>"),
        std::string("<Landmarks><Landmark Position=\"1 2 3")}) {
    const fs::path p = write("lbad.xml", text);
    const auto l = plus_landmarks(p);
    ASSERT_FALSE(l) << text;
    EXPECT_NE(l.error().find(p.string()), std::string::npos) << l.error();
  }
}

TEST(RealReaders, AnOpenCvFileIsReadByKeyAndAHostileOneRefused) {
  const fs::path good = write("i.yml",
                              "%YAML:1.0\nM1: !!opencv-matrix\n  rows: 1\n  cols: 2\n  dt: d\n"
                              "  data: [ 1.5, 2.5 ]\nrms: 0.39\n");
  const auto m = yml_matrix(good, "M1", 1, 2);
  ASSERT_TRUE(m) << m.error();
  EXPECT_EQ(m->at<double>(0, 1), 2.5);
  const auto r = yml_number(good, "rms");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(*r, 0.39);
  EXPECT_FALSE(yml_matrix(good, "M1", 3, 3));  // smaller than asked
  const auto missing = yml_matrix(good, "M2", 1, 2);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("M2"), std::string::npos) << missing.error();
  for (const std::string& text : {std::string(""), std::string("%YAML:1.0\nM1: [ 1, "),
                                  std::string("\x01\x02garbage{{{"), std::string("<opencv_")}) {
    const fs::path p = write("bad.yml", text);
    const auto b = yml_matrix(p, "M1", 1, 2);
    ASSERT_FALSE(b) << text;
    EXPECT_NE(b.error().find(p.string()), std::string::npos) << b.error();
  }
}

}  // namespace
}  // namespace tofnav::eval
