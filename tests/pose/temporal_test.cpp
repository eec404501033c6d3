// TemporalDepthFilter on analytic clouds: a still plane with white noise (the noise falls as
// 1/sqrt(frames)), a step (starts over, no ghost), a plane sliding along the line of sight
// (its lag stays within the gate), holes and pauses.
#include "pose/temporal.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "synthetic.hpp"

namespace tofnav::pose {
namespace {

constexpr int kW = 40, kH = 30;

/// A fronto-parallel plane at depth z: points on the rays of a 1-px-per-mm-at-1-m camera.
camera::OrganizedCloud plane(double z, double noise_sd, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_sd);
  return test::on_unit_rays(kW, kH, [&](int, int) { return z + (noise_sd > 0 ? n(rng) : 0.0); });
}

double depth_sd(const camera::OrganizedCloud& c, double z) {
  double sq = 0;
  for (const auto& p : c.points) sq += (p.z() - z) * (p.z() - z);
  return std::sqrt(sq / static_cast<double>(c.points.size()));
}

TEST(TemporalDepthFilter, StillPlaneNoiseFallsAsOneOverSqrtFrames) {
  std::mt19937 rng(3);
  TemporalParams params;
  params.frames = 4;
  TemporalDepthFilter filter(params);
  const auto noise = [](double) { return 10.0; };
  double sd_last = 0;
  for (int f = 0; f < 12; ++f) {
    const camera::OrganizedCloud out = filter.apply(plane(1000, 10, rng), 33.0 * f, noise);
    sd_last = depth_sd(out, 1000);
    if (f == 0) {
      EXPECT_NEAR(sd_last, 10.0, 0.8);
    }
  }
  // A few pixels start over on a noise outlier (3-sigma gates): nearly all average 4.
  int full = 0;
  for (std::uint8_t c : filter.counts()) full += c == 4;
  EXPECT_GE(full, 0.95 * kW * kH);
  EXPECT_NEAR(sd_last, 10.0 / 2.0, 0.6);
  EXPECT_NEAR(filter.noise_factor(), 0.5, 0.03);
}

TEST(TemporalDepthFilter, StepStartsOverWithoutGhost) {
  std::mt19937 rng(5);
  TemporalDepthFilter filter;
  const auto noise = [](double) { return 5.0; };
  for (int f = 0; f < 6; ++f) filter.apply(plane(800, 5, rng), 33.0 * f, noise);
  // The plane jumps 60 mm nearer (12 sigma): every pixel starts over at the new depth.
  const camera::OrganizedCloud now = plane(740, 5, rng);
  const camera::OrganizedCloud out = filter.apply(now, 33.0 * 6, noise);
  for (std::size_t i = 0; i < out.points.size(); ++i) {
    EXPECT_EQ(filter.counts()[i], 1);
    EXPECT_FLOAT_EQ(out.points[i].z(), now.points[i].z());
  }
}

TEST(TemporalDepthFilter, SlidingSurfaceLagsLessThanTheGate) {
  // Noise-free depth declared 10 mm noisy, sliding 5 mm per frame away from the camera: the
  // mean of n frames lags (n - 1) x 2.5 mm; the neighbourhood gate (3 sigma x sqrt(1 + 1/n)
  // / 3 over 9 pixels, 11-14 mm) starts the window over before the lag reaches 1 sigma.
  std::mt19937 rng(7);
  TemporalDepthFilter filter;
  const auto noise = [](double) { return 10.0; };
  double worst = 0;
  bool restarted = false;
  for (int f = 0; f < 30; ++f) {
    const double z = 900 + 5.0 * f;
    const camera::OrganizedCloud out = filter.apply(plane(z, 0, rng), 33.0 * f, noise);
    worst = std::max(worst, depth_sd(out, z));
    if (f > 4 && filter.counts()[(kH / 2) * kW + kW / 2] == 1) restarted = true;
  }
  EXPECT_TRUE(restarted);
  EXPECT_LE(worst, 10.0);
  EXPECT_GT(worst, 0.0);  // it does average (lag), not pass the frame through
}

TEST(TemporalDepthFilter, HolesStayHolesAndPausesStartOver) {
  std::mt19937 rng(9);
  TemporalDepthFilter filter;
  const auto noise = [](double) { return 5.0; };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int f = 0; f < 5; ++f) filter.apply(plane(600, 5, rng), 33.0 * f, noise);
  camera::OrganizedCloud holed = plane(600, 5, rng);
  holed.points[7] = Eigen::Vector3f(nan, nan, nan);
  camera::OrganizedCloud out = filter.apply(holed, 33.0 * 5, noise);
  EXPECT_FALSE(camera::OrganizedCloud::valid(out.points[7]));
  EXPECT_EQ(filter.counts()[7], 0);
  out = filter.apply(plane(600, 5, rng), 33.0 * 6, noise);
  EXPECT_EQ(filter.counts()[7], 1);  // back, with no past
  EXPECT_EQ(filter.counts()[8], 4);
  // A pause longer than max_gap_ms, and a cloud of another size: every pixel starts over.
  filter.apply(plane(600, 5, rng), 33.0 * 6 + 1000, noise);
  EXPECT_EQ(filter.counts()[8], 1);
  camera::OrganizedCloud small = plane(600, 5, rng);
  small.width = kW / 2;
  small.height = kH;
  small.points.resize(static_cast<std::size_t>(kW / 2) * kH);
  filter.apply(small, 33.0 * 6 + 1033, noise);
  EXPECT_EQ(filter.counts().size(), small.points.size());
  EXPECT_EQ(filter.counts()[8], 1);
}

}  // namespace
}  // namespace tofnav::pose
