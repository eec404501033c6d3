// The pipeline's instrument checks on analytic scenes: a "lollipop" (a ball on the end of a
// square rod, the impactor's cup on its shaft in miniature) ray-cast exactly through a pinhole.

#include "pipeline/instrument_checks.hpp"

#include "pose/flip.hpp"
#include "pose/synthetic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <optional>

namespace tofnav::pipeline {
namespace {

constexpr double kBall = 25;                     // ball radius, centre at the model origin
constexpr double kRodHalf = 8;                   // rod half width
constexpr double kRodStart = 25, kRodEnd = 185;  // rod along +z

camera::PinholeCamera test_camera() {
  return camera::PinholeCamera::from_fov(320, 240, 70, 55);
}

pose::Model lollipop() {
  std::vector<Eigen::Vector3f> points, normals;
  // Ball: Fibonacci sphere.
  const int n = 1500;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z), phi = i * 2.39996323;
    const Eigen::Vector3f u(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    points.push_back(float(kBall) * u);
    normals.push_back(u);
  }
  // Rod: the four long faces and the far end cap, 2 mm grid.
  for (double z = kRodStart; z <= kRodEnd; z += 2)
    for (double s = -kRodHalf; s <= kRodHalf; s += 2) {
      points.emplace_back(float(kRodHalf), float(s), float(z));
      normals.emplace_back(1, 0, 0);
      points.emplace_back(float(-kRodHalf), float(s), float(z));
      normals.emplace_back(-1, 0, 0);
      points.emplace_back(float(s), float(kRodHalf), float(z));
      normals.emplace_back(0, 1, 0);
      points.emplace_back(float(s), float(-kRodHalf), float(z));
      normals.emplace_back(0, -1, 0);
    }
  for (double x = -kRodHalf; x <= kRodHalf; x += 2)
    for (double y = -kRodHalf; y <= kRodHalf; y += 2) {
      points.emplace_back(float(x), float(y), float(kRodEnd));
      normals.emplace_back(0, 0, 1);
    }
  auto model = pose::build_model_from_points(points, normals);
  EXPECT_TRUE(model.ok()) << model.error();
  return std::move(*model);
}

/// The ray's first hit of a sphere in front of the camera.
std::optional<double> ball_hit(const Eigen::Vector3d& ray, const Eigen::Vector3d& c, double r) {
  const auto t = pose::test::sphere_hit(ray, c, r);
  return t && *t > 0 ? t : std::nullopt;
}

/// Box with half sizes h centred at `centre` in the frame `to_camera`.
std::optional<double> box_hit(const Eigen::Vector3d& ray, const Eigen::Isometry3d& to_camera,
                              const Eigen::Vector3d& centre, const Eigen::Vector3d& h) {
  return pose::test::box_hit(ray, to_camera * Eigen::Translation3d(centre), h);
}

using Hit = std::function<std::optional<double>(const Eigen::Vector3d&)>;

/// Nearest of the hits along every pixel's ray (unit z, so t is the depth).
camera::OrganizedCloud cast(const camera::PinholeCamera& cam, const std::vector<Hit>& hits) {
  camera::OrganizedCloud cloud;
  cloud.width = cam.width;
  cloud.height = cam.height;
  cloud.points.assign(std::size_t(cam.width) * cam.height,
                      Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d ray = cam.ray(Eigen::Vector2d(x, y));
      std::optional<double> best;
      for (const Hit& h : hits)
        if (auto z = h(ray); z && (!best || *z < *best)) best = z;
      if (best) cloud.points[std::size_t(y) * cam.width + x] = (ray * *best).cast<float>();
    }
  return cloud;
}

/// The model lying across the view at 500 mm: model z -> camera x, turned 20 deg towards the
/// camera, ball on the left.
Eigen::Isometry3d lying_pose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
  pose.translation() = Eigen::Vector3d(-80, 0, 500);
  return pose;
}

std::vector<Hit> lollipop_hits(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d ball = pose * Eigen::Vector3d::Zero();
  const Eigen::Vector3d rod_centre(0, 0, (kRodStart + kRodEnd) / 2);
  const Eigen::Vector3d rod_half(kRodHalf, kRodHalf, (kRodEnd - kRodStart) / 2);
  Hit wall = [](const Eigen::Vector3d&) { return std::optional<double>(900.0); };
  return {[=](const Eigen::Vector3d& r) { return ball_hit(r, ball, kBall); },
          [=](const Eigen::Vector3d& r) { return box_hit(r, pose, rod_centre, rod_half); }, wall};
}

TEST(InstrumentChecks, AFullViewTellsTheEndsApart) {
  const pose::Model model = lollipop();
  const auto cam = test_camera();
  const Eigen::Isometry3d pose = lying_pose();
  const auto cloud = cast(cam, lollipop_hits(pose));
  for (const bool icp : {false, true}) {
    pose::Refine refine;
    if (icp)
      refine = [&](const Eigen::Isometry3d& start) {
        return pose::refine_icp(model, start, cloud, cam);
      };
    const auto flip = pose::check_flip(model, pose, cloud, cam, {}, refine);
    ASSERT_TRUE(flip);
    EXPECT_LT(flip->ratio(), 0.5) << "the ball end must make the flipped pose clearly worse (icp "
                                  << icp << ")";
  }
  // A pose off the measured surface has no evidence of its own.
  Eigen::Isometry3d away = pose;
  away.translation().z() += 100;
  EXPECT_FALSE(pose::check_flip(model, away, cloud, cam, {}));
}

TEST(InstrumentChecks, TheRodAloneInViewIsAmbiguous) {
  const pose::Model model = lollipop();
  const auto cam = test_camera();
  const Eigen::Isometry3d pose = lying_pose();
  std::vector<Hit> hits = lollipop_hits(pose);
  // Two "hands" 150 mm in front, on the lines of sight of the ends, hide both ends; only the
  // middle of the rod is seen.
  for (const double z : {-5.0, 165.0}) {
    const Eigen::Vector3d end = pose * Eigen::Vector3d(0, 0, z);
    Eigen::Isometry3d hand = Eigen::Isometry3d::Identity();
    hand.translation() = end * (1 - 150 / end.norm());
    hits.push_back([=](const Eigen::Vector3d& r) {
      return box_hit(r, hand, Eigen::Vector3d::Zero(), Eigen::Vector3d(30, 40, 10));
    });
  }
  const auto cloud = cast(cam, hits);
  const auto flip = pose::check_flip(model, pose, cloud, cam, {});
  ASSERT_TRUE(flip);
  EXPECT_GT(flip->ratio(), 0.8) << "with the ends hidden the flip explains the view as well";
}

TEST(InstrumentChecks, ForegroundShareCountsSupportedPointsOnForeground) {
  const pose::Model model = lollipop();
  const auto cam = test_camera();
  const Eigen::Isometry3d pose = lying_pose();
  const auto cloud = cast(cam, lollipop_hits(pose));
  Image8 all(cam.width, cam.height, 255), none(cam.width, cam.height, 0);
  EXPECT_DOUBLE_EQ(foreground_share(model, pose, cloud, cam, all, 3.0).value_or(-1), 1.0);
  EXPECT_DOUBLE_EQ(foreground_share(model, pose, cloud, cam, none, 3.0).value_or(-1), 0.0);
  // Foreground only right of the image centre: the rod's far part, not the ball.
  Image8 right(cam.width, cam.height, 0);
  for (int y = 0; y < cam.height; ++y)
    for (int x = cam.width / 2; x < cam.width; ++x) right(x, y) = 255;
  const double share = foreground_share(model, pose, cloud, cam, right, 3.0).value_or(-1);
  EXPECT_GT(share, 0.1);
  EXPECT_LT(share, 0.9);
  // A pose 100 mm off the measured surface has no support at all.
  Eigen::Isometry3d away = pose;
  away.translation().z() += 100;
  EXPECT_FALSE(foreground_share(model, away, cloud, cam, all, 3.0));
}

TEST(InstrumentChecks, InstrumentPixelsCoverTheProjectedModelWithItsMargin) {
  const pose::Model model = lollipop();
  const auto cam = test_camera();
  const Eigen::Isometry3d pose = lying_pose();
  const Image8 mask = instrument_pixels(model, pose, cam, 20.0);
  const Eigen::Vector2d ball = cam.project(pose * Eigen::Vector3d::Zero());
  EXPECT_EQ(mask(int(std::lround(ball.x())), int(std::lround(ball.y()))), 255);
  // 20 mm above the ball's top edge at ~480 mm depth is ~ (25 + 20) x fy / z px: inside; far
  // above it is not.
  const int top = int(std::lround(ball.y() - (kBall + 10) * cam.fy / 480));
  EXPECT_EQ(mask(int(std::lround(ball.x())), top), 255);
  EXPECT_EQ(mask(int(std::lround(ball.x())), 2), 0);
  EXPECT_EQ(mask(0, 0), 0);
}

}  // namespace
}  // namespace tofnav::pipeline
