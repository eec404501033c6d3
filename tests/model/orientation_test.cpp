// Orientation: every face outward whatever the file says, counted (issue 22).
#include <gtest/gtest.h>

#include "model/orientation.hpp"
#include "sim/impactor.hpp"
#include "sim/shapes.hpp"
#include "variants.hpp"

namespace tofnav::model {
namespace {

/// Faces of `got` wound as in `want` (same face order, the same three vertices).
std::size_t faces_wound_as(const geometry::Mesh& got, const geometry::Mesh& want) {
  std::size_t same = 0;
  for (std::size_t i = 0; i < want.faces.size(); ++i) {
    const auto& g = got.faces[i];
    const auto& w = want.faces[i];
    // A cyclic rotation of the same vertex order is the same winding.
    for (int r = 0; r < 3; ++r)
      if (g[0] == w[r] && g[1] == w[(r + 1) % 3] && g[2] == w[(r + 2) % 3]) {
        ++same;
        break;
      }
  }
  return same;
}

TEST(Orientation, TheBuiltInImpactorIsLeftAsItIs) {
  geometry::Mesh m = sim::impactor_mesh();
  const geometry::Mesh original = m;
  const OrientationReport r = orient_outward(m);
  EXPECT_EQ(r.reversed, 0u);
  EXPECT_EQ(faces_wound_as(m, original), original.faces.size());
  EXPECT_EQ(r.open_patches, 0);
  EXPECT_GE(r.closed_patches, 3);  // cup, shaft, handle
  EXPECT_GT(r.closed_volume, 0);
}

TEST(Orientation, AnInwardMeshIsReversedWhole) {
  const geometry::Mesh original = sim::impactor_mesh();
  geometry::Mesh m = test::inward(original);
  const OrientationReport r = orient_outward(m);
  EXPECT_EQ(r.reversed, original.faces.size());
  EXPECT_EQ(faces_wound_as(m, original), original.faces.size());
}

TEST(Orientation, MixedWindingIsMadeConsistentAndOutward) {
  const geometry::Mesh original = sim::impactor_mesh();
  geometry::Mesh m = test::mixed(original);
  const std::size_t wrong = original.faces.size() - faces_wound_as(m, original);
  ASSERT_GT(wrong, original.faces.size() / 5);
  const OrientationReport r = orient_outward(m);
  EXPECT_EQ(r.reversed, wrong);
  EXPECT_EQ(faces_wound_as(m, original), original.faces.size());
}

TEST(Orientation, ATriangleSoupIsOrientedFaceByFace) {
  // No shared vertices at all: every face its own (open) patch, decided by visibility.
  geometry::Mesh soup;
  const geometry::Mesh box = sim::box({40, 60, 200});
  for (const auto& f : box.faces) {
    const auto base = static_cast<std::int32_t>(soup.vertices.size());
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(box.vertices[f[k]]);
    soup.faces.push_back({base, base + 2, base + 1});  // all inward
  }
  const OrientationReport r = orient_outward(soup);
  EXPECT_EQ(r.reversed, soup.faces.size());
  for (std::size_t i = 0; i < soup.faces.size(); ++i) {
    const auto& f = soup.faces[i];
    const Eigen::Vector3f n = (soup.vertices[f[1]] - soup.vertices[f[0]])
                                  .cross(soup.vertices[f[2]] - soup.vertices[f[0]]);
    const Eigen::Vector3f c = (soup.vertices[f[0]] + soup.vertices[f[1]] + soup.vertices[f[2]]) / 3;
    EXPECT_GT(n.dot(c), 0) << "face " << i;  // the box is centred: outward = away from 0
  }
}

TEST(Orientation, AnOpenCupShellFacesOutOfItsConvexSide) {
  // Only the outer dome of the cup: an open hemisphere, wound inward in the file.
  geometry::Mesh dome;
  const geometry::Mesh full = sim::impactor_mesh();
  for (const auto& f : full.faces) {
    const Eigen::Vector3f c = (full.vertices[f[0]] + full.vertices[f[1]] + full.vertices[f[2]]) / 3;
    if (c.z() < -0.5f && c.norm() > 24.5f) dome.faces.push_back({f[0], f[2], f[1]});
  }
  dome.vertices = full.vertices;
  ASSERT_GT(dome.faces.size(), 100u);
  const OrientationReport r = orient_outward(dome);
  EXPECT_EQ(r.open_patches, 1);
  EXPECT_EQ(r.closed_patches, 0);
  EXPECT_EQ(r.reversed, dome.faces.size());
}

TEST(Orientation, AFlatSheetIsAmbiguousAndKeepsTheFilesMajority) {
  geometry::Mesh sheet = sim::grid(100, 100, 10, 10);
  for (std::size_t i = 0; i < sheet.faces.size(); i += 4)
    std::swap(sheet.faces[i][1], sheet.faces[i][2]);
  const std::size_t minority = (sheet.faces.size() + 3) / 4;
  const OrientationReport r = orient_outward(sheet);
  EXPECT_EQ(r.ambiguous_patches, 1);
  EXPECT_EQ(r.reversed, minority);
}

TEST(Orientation, ACavityInsideASolidFacesIntoTheCavity) {
  // A hollow box: outer shell and an inner (cavity) shell; both wound away from the centre in
  // the file, so the cavity's normals point into the material: ray parity reverses it.
  geometry::Mesh m = sim::box({100, 100, 100});
  const geometry::Mesh inner = sim::box({50, 50, 50});
  sim::append(m, inner);
  const std::size_t outer_faces = m.faces.size() - inner.faces.size();
  const OrientationReport r = orient_outward(m);
  EXPECT_EQ(r.closed_patches, 2);
  EXPECT_EQ(r.reversed, inner.faces.size());
  for (std::size_t i = outer_faces; i < m.faces.size(); ++i) {
    const auto& f = m.faces[i];
    const Eigen::Vector3f n =
        (m.vertices[f[1]] - m.vertices[f[0]]).cross(m.vertices[f[2]] - m.vertices[f[0]]);
    const Eigen::Vector3f c = (m.vertices[f[0]] + m.vertices[f[1]] + m.vertices[f[2]]) / 3;
    EXPECT_LT(n.dot(c), 0) << "cavity face " << i;
  }
  EXPECT_NEAR(r.closed_volume, 100.0 * 100 * 100 - 50.0 * 50 * 50, 1.0);
}

TEST(Orientation, ASliverShorterThanTheWeldToleranceIsAPatchOfItsOwn) {
  // Found by fuzz_instrument_model: two vertices of a face welded into one.
  geometry::Mesh m = sim::box({40, 60, 200});
  const auto base = static_cast<std::int32_t>(m.vertices.size());
  m.vertices.push_back({0, 0, 150});
  m.vertices.push_back({1e-7f, 0, 150});
  m.vertices.push_back({0, 5, 150});
  m.faces.push_back({base, base + 1, base + 2});
  const OrientationReport r = orient_outward(m);
  EXPECT_EQ(r.closed_patches, 1);
  EXPECT_EQ(r.open_patches, 1);
}

}  // namespace
}  // namespace tofnav::model
