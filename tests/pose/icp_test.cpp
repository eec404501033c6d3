// Point-to-plane ICP on an exactly ray-cast box: convergence from known offsets, reported
// residual and inliers; and verification telling the true pose from shifted ones.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "pose/icp.hpp"
#include "pose/model.hpp"
#include "pose/verify.hpp"
#include "synthetic.hpp"

namespace tofnav::pose {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct BoxScene {
  camera::PinholeCamera cam = test::test_camera();
  Eigen::Vector3d half{40, 30, 20};
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  camera::OrganizedCloud cloud;
  Model model;

  BoxScene() {
    truth.linear() = (Eigen::AngleAxisd(35 * kDeg, Eigen::Vector3d::UnitX()) *
                      Eigen::AngleAxisd(-40 * kDeg, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(15 * kDeg, Eigen::Vector3d::UnitZ()))
                         .toRotationMatrix();
    truth.translation() = Eigen::Vector3d(15, -10, 520);
    const Eigen::Vector3d back_n(0, 0, -1);
    cloud = test::cast(cam, [&](const Eigen::Vector3d& ray) -> std::optional<double> {
      if (auto z = test::box_hit(ray, truth, half)) return z;
      return test::plane_hit(ray, back_n, -800.0);  // a wall behind
    });
    ModelParams p;
    p.symmetric_about_z = false;
    p.sample_step_mm = 2.0;
    auto m = build_model(test::box_mesh(half), p);
    EXPECT_TRUE(m.ok()) << m.error();
    model = std::move(m.value());
  }
};

Eigen::Isometry3d perturbed(const Eigen::Isometry3d& pose, const Eigen::Vector3d& shift,
                            const Eigen::Vector3d& axis, double angle_deg) {
  Eigen::Isometry3d out = pose;
  const Eigen::Vector3d c = pose.translation();
  out.linear() =
      Eigen::AngleAxisd(angle_deg * kDeg, axis.normalized()).toRotationMatrix() * pose.linear();
  out.translation() = c + shift;
  return out;
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

TEST(PoseIcp, ConvergesFromKnownOffsets) {
  const BoxScene s;
  const struct {
    Eigen::Vector3d shift, axis;
    double deg;
  } cases[] = {{{4, -3, 5}, {1, 1, 0}, 4},
               {{-6, 2, -4}, {0, 1, 1}, -5},
               {{0, 0, 8}, {1, 0, 0}, 0},
               {{3, 3, 0}, {0, 0, 1}, 8}};
  for (const auto& c : cases) {
    const IcpResult r =
        refine_icp(s.model, perturbed(s.truth, c.shift, c.axis, c.deg), s.cloud, s.cam);
    EXPECT_TRUE(r.converged);
    EXPECT_LT((r.model_to_camera.translation() - s.truth.translation()).norm(), 0.1);
    EXPECT_LT(rotation_error_deg(r.model_to_camera, s.truth), 0.1);
    EXPECT_LT(r.rms_mm, 0.1);
    EXPECT_GT(r.inliers, 300);
  }
}

TEST(PoseIcp, ALockedDirectionStaysWhereItWasPut) {
  // From the true pose shifted 5 mm along a direction pinned (IcpParams::locked_direction):
  // the reference point keeps its position along it, the fit of the free degrees of freedom
  // cannot explain the offset (the residual stays above the converged one); unlocked, the same
  // start converges to the truth (ConvergesFromKnownOffsets).
  const BoxScene s;
  const Eigen::Vector3d u = Eigen::Vector3d(1, 0.5, -0.3).normalized();
  const Eigen::Isometry3d start = perturbed(s.truth, 5.0 * u, {0, 1, 0}, 2);
  IcpParams locked;
  locked.locked_direction = 3.0 * u;  // any length
  const IcpResult r = refine_icp(s.model, start, s.cloud, s.cam, locked);
  const IcpResult free = refine_icp(s.model, start, s.cloud, s.cam);
  const Eigen::Vector3d c0 = start * s.model.centre, c1 = r.model_to_camera * s.model.centre;
  EXPECT_NEAR(u.dot(c1 - c0), 0.0, 0.01);
  EXPECT_GT(r.inliers, 300);
  EXPECT_GT(r.rms_mm, 10 * free.rms_mm);
  EXPECT_LT((free.model_to_camera.translation() - s.truth.translation()).norm(), 0.1);
}

TEST(PoseIcp, FreeSpacePairsTakeBackASlideTheDepthCannotSee) {
  // The box seen face on in front of a wall, started 8 mm (3.5 px) off sideways: every pair the
  // depth gives is on the front face, whose normal says nothing about the sideways position;
  // the model points slid past the box's edge see the wall, 280 mm behind, and are trimmed.
  // Free-space pairs pull them back across the line of sight to the box's edge.
  BoxScene s;
  s.truth.linear().setIdentity();
  const camera::OrganizedCloud cloud =
      test::cast(s.cam, [&](const Eigen::Vector3d& ray) -> std::optional<double> {
        if (auto z = test::box_hit(ray, s.truth, s.half)) return z;
        return test::plane_hit(ray, Eigen::Vector3d(0, 0, -1), -800.0);
      });
  for (const Eigen::Vector3d& shift :
       {Eigen::Vector3d(8, 0, 0), Eigen::Vector3d(0, -8, 0), Eigen::Vector3d(-6, 5, 0)}) {
    const Eigen::Isometry3d start = perturbed(s.truth, shift, {0, 0, 1}, 0);
    IcpParams plain;
    IcpParams pulled;
    pulled.free_space_reach_px = 4;
    const IcpResult a = refine_icp(s.model, start, cloud, s.cam, plain);
    const IcpResult b = refine_icp(s.model, start, cloud, s.cam, pulled);
    const double before = (a.model_to_camera.translation() - s.truth.translation()).norm();
    const double after = (b.model_to_camera.translation() - s.truth.translation()).norm();
    const Eigen::Vector3d off = b.model_to_camera.translation() - s.truth.translation();
    std::printf(
        "slid (%.0f %.0f) mm: plain ICP %.2f mm off, with free-space pairs %.2f (%.2f %.2f %.2f)\n",
        shift.x(), shift.y(), before, after, off.x(), off.y(), off.z());
    // The box's edge is measured to a pixel (2.3 mm at 520 mm): in each direction across the
    // line of sight the pose is within one, in depth the front face holds it.
    EXPECT_GT(before, 0.6 * shift.norm()) << "the depth alone took it back: nothing to test";
    EXPECT_LT(std::abs(off.x()), 520 / s.cam.fx) << shift.transpose();
    EXPECT_LT(std::abs(off.y()), 520 / s.cam.fy) << shift.transpose();
    EXPECT_LT(std::abs(off.z()), 0.1) << shift.transpose();
    EXPECT_LT(rotation_error_deg(b.model_to_camera, s.truth), 0.5);
    EXPECT_NEAR(b.rms_mm, 0.0, 0.1);  // the pulls are not depth residuals
  }
}

TEST(PoseIcp, FailsCleanlyWithNothingToMatch) {
  const BoxScene s;
  camera::OrganizedCloud empty = s.cloud;
  for (auto& p : empty.points) p = Eigen::Vector3f::Constant(std::nanf(""));
  const IcpResult r = refine_icp(s.model, s.truth, empty, s.cam);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.inliers, 0);
}

TEST(PoseVerify, TruePoseBeatsShiftedAndSunkPoses) {
  const BoxScene s;
  const Verification t = verify_pose(s.model, s.model.verify_points, s.truth, s.cloud, s.cam);
  EXPECT_GT(t.score, 0.95);
  EXPECT_GT(t.contour_share, 0.9);
  EXPECT_LT(t.violated, 0.05 * t.facing);  // silhouette points rounded onto the wall
  // In front of the box (free space), and pushed into it.
  for (double dz : {-25.0, 25.0}) {
    Eigen::Isometry3d moved = s.truth;
    moved.translation().z() += dz;
    const Verification v = verify_pose(s.model, s.model.verify_points, moved, s.cloud, s.cam);
    EXPECT_LT(v.rank(), 0.5 * t.rank()) << dz;
  }
}

// A box turned 78 deg about the camera's y axis: its +x face seen nearly frontally
// (|cos| 0.98), its -z face at grazing incidence (|cos| 0.21). Where a face's measured depth lies
// 30 mm behind it (multipath carries a grazing pixel's depth away), the grazing face is no
// evidence of free space, the frontal face still is.
TEST(PoseVerify, DepthBehindAGrazingFaceIsNeutralBehindAFrontalFaceFreeSpace) {
  const camera::PinholeCamera cam = test::test_camera();
  const Eigen::Vector3d half(40, 30, 20);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(78 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0, 0, 520);
  // Depth with the face whose outward normal in the box frame is `pushed` moved back 30 mm.
  auto cloud_with = [&](const Eigen::Vector3d& pushed) {
    return test::cast(cam, [&](const Eigen::Vector3d& ray) -> std::optional<double> {
      std::optional<double> z = test::box_hit(ray, truth, half);
      if (!z) return test::plane_hit(ray, Eigen::Vector3d(0, 0, -1), -900.0);
      const Eigen::Vector3d q = truth.inverse() * (ray * *z);
      if (q.cwiseQuotient(half).dot(pushed) > 0.999) *z += 30;
      return z;
    });
  };
  ModelParams mp;
  mp.symmetric_about_z = false;
  mp.sample_step_mm = 2.0;
  const auto model = build_model(test::box_mesh(half), mp);
  ASSERT_TRUE(model.ok()) << model.error();
  VerifyParams off;
  off.grazing_cos = 0;
  auto check = [&](const Eigen::Vector3d& pushed, const VerifyParams& p) {
    return verify_pose(*model, model->verify_points, truth, cloud_with(pushed), cam, p);
  };
  const Verification grazing = check(-Eigen::Vector3d::UnitZ(), VerifyParams{});
  const Verification grazing_off = check(-Eigen::Vector3d::UnitZ(), off);
  const Verification frontal = check(Eigen::Vector3d::UnitX(), VerifyParams{});
  std::printf("violation share: grazing face pushed %.3f (rule off %.3f), frontal face %.3f\n",
              grazing.violation_share, grazing_off.violation_share, frontal.violation_share);
  EXPECT_LT(grazing.violation_share, 0.03);
  EXPECT_GT(grazing.score, 0.9);
  EXPECT_GT(grazing_off.violation_share, 0.3);  // what the rule takes away
  EXPECT_GT(frontal.violation_share, 0.2);      // a frontal face seen through stays free space
  EXPECT_LT(frontal.score, 0.7);
}

TEST(PoseModel, RejectsBadInput) {
  EXPECT_FALSE(build_model(geometry::Mesh{}).ok());
  geometry::Mesh degenerate;
  degenerate.vertices = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  degenerate.faces = {{0, 1, 2}};
  EXPECT_FALSE(build_model(degenerate).ok());
  geometry::Mesh bad = test::box_mesh({10, 10, 10});
  bad.faces.push_back({0, 1, 99});
  const auto r = build_model(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("99"), std::string::npos);
  ModelParams p;
  p.pair_max_frac = 0.01;
  EXPECT_FALSE(build_model(test::box_mesh({10, 10, 10}), p).ok());
}

TEST(PoseModel, SamplesUniformlyWithOutwardNormals) {
  const auto m = build_model(test::box_mesh({40, 30, 20}));
  ASSERT_TRUE(m.ok()) << m.error();
  // Surface 2 (80x60 + 80x40 + 60x40) = 17600 mm^2 at a step of 2 mm (diameter 108 / 100,
  // clamped to 2): one point per voxel, between ~0.5 and 1.5 points per step^2 of area.
  EXPECT_NEAR(m->sample_step_mm, 2.0, 1e-9);
  EXPECT_GT(m->points.size(), 0.5 * 17600 / 4);
  EXPECT_LT(m->points.size(), 1.5 * 17600 / 4);
  for (std::size_t i = 0; i < m->points.size(); ++i) {
    EXPECT_GT(m->points[i].dot(m->normals[i]), 0) << i;  // outward for a convex body
  }
}

}  // namespace
}  // namespace tofnav::pose
