// The whole-model fit (model_fit.hpp) on synthetic data with known noise: a plate seen by a
// coarse camera with Gaussian depth noise along each pixel's ray, blob centres at the exact
// projections of the sphere centres plus Gaussian noise. Checks that the fit recovers the pose
// from a perturbed start, that its covariance is consistent with its errors (mean normalised
// estimation error squared near 6, the pose's dof), and its refusals.
#include <random>

#include <gtest/gtest.h>

#include "drf/model_fit.hpp"
#include "geometry/rotation.hpp"
#include "test_util.hpp"

namespace tofnav::drf {
namespace {

const camera::PinholeCamera kCamera = camera::PinholeCamera::from_fov(224, 172, 62.0, 45.0);

struct Synthetic {
  camera::OrganizedCloud cloud;
  std::vector<Eigen::Vector2d> blobs;  ///< per model marker
};

// The plate (tool z = -offset, markers' box + margin) where a pixel's centre ray meets it,
// outside the spheres' footprints; NaN elsewhere.
Synthetic render(const MarkerGeometry& g, const Eigen::Isometry3d& pose, double depth_sigma,
                 double blob_sigma_px, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Synthetic s;
  s.cloud.width = kCamera.width;
  s.cloud.height = kCamera.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.cloud.points.assign(static_cast<std::size_t>(kCamera.width * kCamera.height),
                        Eigen::Vector3f(nan, nan, nan));
  Eigen::AlignedBox2d box;
  for (const auto& m : g.markers) box.extend(m.head<2>());
  box.min().array() -= *g.plate_margin;
  box.max().array() += *g.plate_margin;
  const Eigen::Vector3d n = pose.linear().col(2);
  const Eigen::Vector3d on_plate = pose * Eigen::Vector3d(0, 0, -*g.plate_offset);
  for (int y = 0; y < kCamera.height; ++y)
    for (int x = 0; x < kCamera.width; ++x) {
      const Eigen::Vector3d d = kCamera.ray(Eigen::Vector2d(x, y)).normalized();
      const double t = n.dot(on_plate) / n.dot(d);
      if (!(t > 0)) continue;
      const Eigen::Vector3d u = pose.inverse() * (t * d);
      if (!box.contains(u.head<2>())) continue;
      bool under_sphere = false;
      for (const auto& m : g.markers)
        under_sphere = under_sphere || (u.head<2>() - m.head<2>()).norm() < g.sphere_radius() + 1;
      if (under_sphere) continue;  // hidden by the sphere or saturated next to it
      s.cloud.points[static_cast<std::size_t>(y * kCamera.width + x)] =
          ((t + depth_sigma * gauss(rng)) * d).cast<float>();
    }
  for (const auto& m : g.markers)
    s.blobs.push_back(kCamera.project(pose * m) +
                      blob_sigma_px * Eigen::Vector2d(gauss(rng), gauss(rng)));
  return s;
}

Eigen::Isometry3d tool_pose(double tilt_deg) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  // Plate facing the camera (+Z towards it), tilted about the camera's x axis.
  p.linear() = (Eigen::AngleAxisd(tilt_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(20.0, -15.0, 700.0);
  return p;
}

Vector6d pose_difference(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  Vector6d d;
  d.head<3>() = estimate.translation() - truth.translation();
  d.tail<3>() = geometry::so3_log(estimate.linear() * truth.linear().transpose());
  return d;
}

TEST(ModelFit, RecoversThePoseWithAConsistentCovariance) {
  const MarkerGeometry g = test::repo_geometry("pelvic-drf");
  ASSERT_TRUE(g.plate_offset && g.plate_margin);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Isometry3d truth = tool_pose(15.0);
  const std::vector<int> index = {0, 1, 2, 3};
  ModelFitParams params;
  params.lateral_sigma_px = 0.1;
#ifdef TOFNAV_SANITIZED
  const int trials = 40;
#else
  const int trials = 200;
#endif
  double nees = 0.0, rot_sq = 0.0, depth_sq = 0.0;
  for (int k = 0; k < trials; ++k) {
    const Synthetic s = render(g, truth, 8.0, 0.1, rng);
    // A start 5 mm and ~3 degrees off, as a ring-depth Horn fit gives on this sensor.
    Eigen::Isometry3d start = truth;
    start.translation() += 5.0 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    start.linear() =
        geometry::so3_exp(0.05 * Eigen::Vector3d(gauss(rng), gauss(rng), 0).normalized()) *
        start.linear();
    const Image16 no_amplitude;
    const ModelFit f =
        fit_tool_model(g, start, index, s.blobs, s.cloud, no_amplitude, kCamera, params);
    ASSERT_TRUE(f.ok) << f.reason;
    // The noise along the plate normal: 8 mm along rays ~15 deg off it; the MAD scale of
    // ~400 points is good to ~0.5 mm (1 SD).
    EXPECT_NEAR(f.plate_sigma_mm, 8.0 * std::cos(15.0 * M_PI / 180.0), 2.0);
    const Vector6d d = pose_difference(f.fit.tool_to_camera, truth);
    nees += d.dot(f.fit.covariance.ldlt().solve(d));
    rot_sq += d.tail<3>().squaredNorm();
    depth_sq += d.z() * d.z();
  }
  nees /= trials;
  const double rot_rms_deg = std::sqrt(rot_sq / trials) * 180.0 / M_PI;
  std::cout << "model fit, 8 mm depth noise, 0.1 px blobs, 700 mm: rotation RMS " << rot_rms_deg
            << " deg, depth RMS " << std::sqrt(depth_sq / trials) << " mm, mean NEES " << nees
            << " (6 expected)\n";
  // 6 dof: the mean of n chi-square(6) draws has SD sqrt(12 / n) (0.25 at 200, 0.55 at 40).
  EXPECT_GT(nees, 6.0 - 4.0 * std::sqrt(12.0 / trials));
  EXPECT_LT(nees, 6.0 + 4.0 * std::sqrt(12.0 / trials));
  EXPECT_LT(rot_rms_deg, 2.0);
}

TEST(ModelFit, RefusesWhatItCannotFit) {
  MarkerGeometry g = test::repo_geometry("pelvic-drf");
  std::mt19937_64 rng(8);
  const Eigen::Isometry3d truth = tool_pose(10.0);
  const Synthetic s = render(g, truth, 2.0, 0.1, rng);
  const Image16 none;
  // Two matched spheres only.
  EXPECT_FALSE(fit_tool_model(g, truth, {0, 1, -1, -1}, s.blobs, s.cloud, none, kCamera).ok);
  // No plate in the cloud.
  camera::OrganizedCloud empty = s.cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : empty.points) p = Eigen::Vector3f(nan, nan, nan);
  const ModelFit f = fit_tool_model(g, truth, {0, 1, 2, 3}, s.blobs, empty, none, kCamera);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.reason.find("plate points"), std::string::npos) << f.reason;
  // No plate declared.
  g.plate_offset.reset();
  EXPECT_FALSE(fit_tool_model(g, truth, {0, 1, 2, 3}, s.blobs, s.cloud, none, kCamera).ok);
}

}  // namespace
}  // namespace tofnav::drf
