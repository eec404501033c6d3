// The whole preparation of a user's mesh: each mis-made variant comes out as the built-in
// impactor, saying what was done; hostile meshes are refused or cleaned, never crash.
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "io/mesh_io.hpp"
#include "model/instrument_mesh.hpp"
#include "sim/impactor.hpp"
#include "variants.hpp"

namespace tofnav::model {
namespace {

std::string joined(const InstrumentMesh& m) {
  std::string s;
  for (const std::string& line : m.messages()) s += line + "\n";
  return s;
}

/// Largest distance of a vertex of `a` from the same vertex of `b`.
double max_vertex_error(const geometry::Mesh& a, const geometry::Mesh& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    worst = std::max(worst, double((a.vertices[i] - b.vertices[i]).norm()));
  }
  return worst;
}

TEST(InstrumentMesh, TheBuiltInImpactorIsUnchanged) {
  const geometry::Mesh original = sim::impactor_mesh();
  const auto m = prepare_instrument_mesh(original);
  ASSERT_TRUE(m) << m.error();
  EXPECT_FALSE(m->frame_moved);
  EXPECT_EQ(m->orientation.reversed, 0u);
  EXPECT_EQ(m->units.units, Units::mm);
  EXPECT_EQ(m->mesh.faces, original.faces);
  EXPECT_EQ(m->mesh.vertices, original.vertices);
  EXPECT_NE(joined(*m).find("winding: 0 of"), std::string::npos) << joined(*m);
}

TEST(InstrumentMesh, EachMisMadeVariantComesOutAsTheBuiltInSayingWhatWasDone) {
  const geometry::Mesh original = sim::impactor_mesh();
  struct Case {
    const char* name;
    geometry::Mesh mesh;
    const char* says;
  };
  const Case cases[] = {
      {"inward", test::inward(original), "faces reversed"},
      {"mixed", test::mixed(original), "faces reversed"},
      {"metres", test::scaled(original, 0.001), "units: m, guessed"},
      {"off-centre", test::moved(original, test::off_centre_pose()), "frame: moved"},
      {"tilted", test::moved(original, test::tilted_pose()), "frame: moved"},
      {"all at once", test::mixed(test::scaled(test::moved(original, test::tilted_pose()), 0.001)),
       "frame: moved"},
  };
  for (const Case& c : cases) {
    const auto m = prepare_instrument_mesh(c.mesh);
    ASSERT_TRUE(m) << c.name << ": " << m.error();
    const std::string said = joined(*m);
    EXPECT_NE(said.find(c.says), std::string::npos) << c.name << ":\n" << said;
    // The same vertices (the spin about Z is fixed by the first vertex off the axis) and the
    // same triangles wound the same way.
    ASSERT_EQ(m->mesh.vertices.size(), original.vertices.size()) << c.name;
    EXPECT_LT(max_vertex_error(m->mesh, original), 1e-3) << c.name;
    std::size_t same_faces = 0;
    for (std::size_t i = 0; i < original.faces.size(); ++i)
      same_faces += m->mesh.faces[i] == original.faces[i];
    EXPECT_GT(same_faces, original.faces.size() * 95 / 100) << c.name;
    // Outward: the enclosed volume is the built-in's.
    EXPECT_GT(m->orientation.closed_volume, 0) << c.name;
    EXPECT_TRUE(m->frame.symmetric) << c.name;
  }
}

TEST(InstrumentMesh, TheFilesFrameIsKeptWhenAsked) {
  InstrumentMeshOptions o;
  o.frame = FrameMode::file;
  const auto m =
      prepare_instrument_mesh(test::moved(sim::impactor_mesh(), test::off_centre_pose()), o);
  ASSERT_TRUE(m);
  EXPECT_FALSE(m->frame_moved);
  EXPECT_NE(joined(*m).find("kept as in the file: the cup centre is 33."), std::string::npos)
      << joined(*m);
}

TEST(InstrumentMesh, AnEmptyMeshIsRefused) {
  EXPECT_FALSE(prepare_instrument_mesh(geometry::Mesh{}));
  geometry::Mesh points;
  points.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const auto r = prepare_instrument_mesh(points);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("no triangles"), std::string::npos) << r.error();
}

TEST(InstrumentMesh, NanVerticesAndDegenerateFacesAreDroppedAndCounted) {
  geometry::Mesh m = sim::impactor_mesh();
  const std::size_t faces = m.faces.size();
  const auto nan = static_cast<std::int32_t>(m.vertices.size());
  m.vertices.push_back(Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  m.vertices.push_back({std::numeric_limits<float>::infinity(), 0, 0});
  m.faces.push_back({0, 1, nan});
  m.faces.push_back({nan + 1, 1, 2});
  m.faces.push_back({3, 3, 4});  // repeated vertex
  m.faces.push_back({0, 0, 0});
  const auto r = prepare_instrument_mesh(m);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->clean.non_finite, 2u);
  EXPECT_EQ(r->clean.degenerate, 2u);
  EXPECT_EQ(r->mesh.faces.size(), faces);
  for (const auto& v : r->mesh.vertices) EXPECT_TRUE(v.allFinite());
  EXPECT_NE(joined(*r).find("dropped 2 with a non-finite vertex and 2 of zero area"),
            std::string::npos)
      << joined(*r);
  geometry::Mesh all_nan;
  all_nan.vertices.assign(3, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  all_nan.faces = {{0, 1, 2}};
  const auto bad = prepare_instrument_mesh(all_nan);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("none of the 1 triangles"), std::string::npos) << bad.error();
}

TEST(InstrumentMesh, IndicesOutOfRangeAndHugeCountsAreRefused) {
  geometry::Mesh m;
  m.vertices = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}};
  m.faces = {{0, 1, 7}};
  const auto r = prepare_instrument_mesh(m);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("vertex 7 of 3"), std::string::npos) << r.error();
  m.faces.assign(4'000'001, {0, 1, 2});
  const auto huge = prepare_instrument_mesh(m);
  ASSERT_FALSE(huge);
  EXPECT_NE(huge.error().find("4000001 triangles"), std::string::npos) << huge.error();
  // A PLY header claiming billions of faces is refused by the reader before any allocation.
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
      "y\nproperty float z\nelement face 4000000000\nproperty list uchar int vertex_indices\n"
      "end_header\n" +
      std::string(36, '\0');
  EXPECT_FALSE(io::parse_ply(ply, "huge.ply"));
}

TEST(InstrumentMesh, ASizeNoUnitMakesPlausibleIsRefusedNamingIt) {
  const auto r = prepare_instrument_mesh(test::scaled(sim::impactor_mesh(), 1e-5));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("implausible"), std::string::npos) << r.error();
  InstrumentMeshOptions o;
  o.units = Units::mm;
  const auto given = prepare_instrument_mesh(test::scaled(sim::impactor_mesh(), 0.001), o);
  ASSERT_FALSE(given);
  EXPECT_NE(given.error().find("0.4028 mm"), std::string::npos) << given.error();
}

TEST(InstrumentMesh, RandomHostileMeshesAreRefusedOrComeOutFiniteAndPlausible) {
  // Vertices anywhere (NaN, inf, 1e30, coincident), indices in and out of range: every
  // result is an error or a finite mesh of a plausible size (the fuzz target's law, run here).
  std::mt19937 rng(3);
  const float specials[] = {std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(), 1e30f, -1e30f, 0.0f};
  int prepared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    geometry::Mesh m;
    const int n = 3 + int(rng() % 40);
    const float scale = std::pow(10.0f, float(int(rng() % 9) - 4));  // 1e-4 .. 1e4
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3f v = Eigen::Vector3f::Random() * scale;
      if (rng() % 10 == 0) v[rng() % 3] = specials[rng() % 5];
      m.vertices.push_back(v);
    }
    const int faces = int(rng() % 60);
    for (int f = 0; f < faces; ++f) {
      const auto pick = [&] { return std::int32_t(rng() % (n + (rng() % 20 == 0 ? 5 : 0))); };
      m.faces.push_back({pick(), pick(), pick()});
    }
    const auto r = prepare_instrument_mesh(m);
    if (!r) continue;
    ++prepared;
    double reach = 0;  // from the first vertex: at most the diameter, unchanged by a move
    for (const auto& v : r->mesh.vertices) {
      ASSERT_TRUE(v.allFinite()) << "trial " << trial;
      reach = std::max(reach, double((v - r->mesh.vertices[0]).norm()));
    }
    EXPECT_LE(reach, 1500.1) << "trial " << trial;
    EXPECT_GE(r->units.size_mm, 20.0) << "trial " << trial;
    EXPECT_LE(r->orientation.reversed, r->mesh.faces.size());
  }
  EXPECT_GT(prepared, 30);  // the law was tested on prepared meshes, not only on refusals
}

}  // namespace
}  // namespace tofnav::model
