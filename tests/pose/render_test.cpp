// The model's rendered depth against exact ray casts of the same solid, and the pixel
// comparison of two poses (pose/render.hpp) on analytic scenes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "pose/render.hpp"
#include "synthetic.hpp"

namespace tofnav::pose {
namespace {

constexpr double kPi = 3.14159265358979323846;

const Eigen::Vector3d kHalf(30, 20, 15);

Eigen::Isometry3d box_pose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(25 * kPi / 180, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(15 * kPi / 180, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(10, -5, 500);
  return pose;
}

Model box_model() {
  auto model = build_model(test::box_mesh(kHalf));
  EXPECT_TRUE(model) << model.error();
  return std::move(*model);
}

void expect_render_matches_cast(const camera::PinholeCamera& cam, const Eigen::Isometry3d& pose,
                                const char* name) {
  const Model model = box_model();
  const auto truth =
      test::cast(cam, [&](const Eigen::Vector3d& r) { return test::box_hit(r, pose, kHalf); });
  ModelDepth depth;
  render_model_depth(model, pose, cam, depth);
  ASSERT_GT(depth.width, 0);
  int both = 0, only_render = 0, only_truth = 0;
  std::vector<double> errors;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const bool hit = camera::OrganizedCloud::valid(truth.at(x, y));
      const float z = depth.at(x, y);
      const bool covered = z != ModelDepth::kEmpty;
      both += hit && covered;
      only_render += covered && !hit;
      only_truth += hit && !covered;
      // Away from the outline (all 8 neighbours on the solid) the depth is the front face's.
      bool interior = hit && covered;
      for (int dy = -1; dy <= 1 && interior; ++dy)
        for (int dx = -1; dx <= 1 && interior; ++dx)
          interior = camera::OrganizedCloud::valid(truth.at(x + dx, y + dy));
      if (interior) errors.push_back(std::abs(z - truth.at(x, y).z()));
    }
  const double iou = double(both) / (both + only_render + only_truth);
  ASSERT_FALSE(errors.empty());
  std::sort(errors.begin(), errors.end());
  const double exact =
      double(std::lower_bound(errors.begin(), errors.end(), 0.1) - errors.begin()) / errors.size();
  std::printf(
      "[render] %s: %d pixels in both, %d only rendered, %d only cast, IoU %.3f; "
      "interior depth within 0.1 mm %.1f %%, max error %.2f mm (step %.1f mm)\n",
      name, both, only_render, only_truth, iou, 100 * exact, errors.back(), model.sample_step_mm);
  EXPECT_GT(both, 400);
  EXPECT_GE(iou, 0.95);  // measured 0.970 (a square splat around each sample: 0.939)
  // Flat faces render flat (tangent-plane discs); next to an edge the nearest sample may lie
  // on the other face, its plane up to a step off. Measured 99.1 %, max 2.05 mm.
  EXPECT_GE(exact, 0.97);
  EXPECT_LE(errors.back(), 1.5 * model.sample_step_mm);
}

TEST(RenderModelDepth, MatchesTheExactCastOfTheSolid) {
  expect_render_matches_cast(test::test_camera(), box_pose(), "box");
}

TEST(RenderModelDepth, FollowsTheLensModelOfADistortedCamera) {
  // Off the image centre, where a distorted ray and the pinhole's differ by pixels.
  camera::PinholeCamera cam = test::test_camera();
  cam.distortion.k1 = -0.25;
  cam.distortion.k2 = 0.08;
  Eigen::Isometry3d pose = box_pose();
  pose.translation().x() += 150;
  pose.translation().y() += 90;
  expect_render_matches_cast(cam, pose, "box, distorted, off centre");
}

TEST(CompareExplanations, TheTruePoseExplainsMoreThanAShiftedOne) {
  const Model model = box_model();
  const auto cam = test::test_camera();
  const Eigen::Isometry3d pose = box_pose();
  const auto cloud = test::cast(cam, [&](const Eigen::Vector3d& r) {
    auto z = test::box_hit(r, pose, kHalf);
    return z ? z : test::plane_hit(r, Eigen::Vector3d::UnitZ(), 800.0);  // a wall behind
  });
  ModelDepth own, same, shifted;
  render_model_depth(model, pose, cam, own);
  render_model_depth(model, pose, cam, same);
  Eigen::Isometry3d moved = pose;
  moved.translation().x() += 20;  // two thirds of the box across the image
  render_model_depth(model, moved, cam, shifted);
  const VerifyParams params;

  const PixelComparison equal = compare_explanations(own, same, cloud, cam, params);
  EXPECT_EQ(equal.a.explained, equal.b.explained);
  EXPECT_EQ(equal.overlap, equal.region);
  EXPECT_GT(equal.a.explained, 0.9 * equal.a.silhouette) << "its own cast";
  EXPECT_LE(equal.a.violated, 0.02 * equal.a.silhouette) << "the edges' overhang only";

  const PixelComparison c = compare_explanations(own, shifted, cloud, cam, params);
  EXPECT_GT(c.overlap, 0);
  EXPECT_LT(c.overlap, c.region);
  // The shifted box sees the wall through its leading part and leaves the trailing part of
  // the true box unexplained.
  EXPECT_GT(c.b.violated, 100);
  EXPECT_LT(c.b.evidence(), 0.5 * c.a.evidence());

  // Far off: no shared pixel.
  Eigen::Isometry3d far = pose;
  far.translation().x() += 200;
  ModelDepth away;
  render_model_depth(model, far, cam, away);
  EXPECT_EQ(compare_explanations(own, away, cloud, cam, params).overlap, 0);
}

TEST(CompareExplanations, AnOccluderInFrontIsNeutral) {
  const Model model = box_model();
  const auto cam = test::test_camera();
  const Eigen::Isometry3d pose = box_pose();
  // A "hand" 100 mm in front of the left half of the box.
  const auto cloud = test::cast(cam, [&](const Eigen::Vector3d& r) -> std::optional<double> {
    if (r.x() * 400 < pose.translation().x()) return 400.0;
    return test::box_hit(r, pose, kHalf);
  });
  ModelDepth own;
  render_model_depth(model, pose, cam, own);
  const PixelComparison c = compare_explanations(own, own, cloud, cam, VerifyParams{});
  EXPECT_GT(c.a.occluded, 0.3 * c.a.silhouette);
  EXPECT_GT(c.a.explained, 0.3 * c.a.silhouette);
  EXPECT_LE(c.a.violated, 0.02 * c.a.silhouette);
  EXPECT_DOUBLE_EQ(c.a.evidence(), c.a.explained - 2.0 * c.a.violated - c.a.misaligned);
}

}  // namespace
}  // namespace tofnav::pose
