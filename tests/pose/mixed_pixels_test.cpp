// Mixed-pixel detection on analytic depth images: a bar in front of a wall with mixed
// outline pixels (flagged, nothing else), a clean step and a steep plane (nothing flagged away
// from the border), a mixed pixel within the noise of its surface (kept), the noise of
// averaged pixels, and the move onto the surface in front.
#include "pose/mixed_pixels.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "synthetic.hpp"

namespace tofnav::pose {
namespace {

constexpr int kW = 40, kH = 30;

/// A cloud whose depth at column x is depth(x), every row alike.
template <class F>
camera::OrganizedCloud columns(F depth) {
  return test::on_unit_rays(kW, kH, [&](int x, int) { return depth(x); });
}

const auto kNoise5 = [](double) { return 5.0; };

/// The columns found mixed in every row, and whether any other pixel is.
std::vector<int> flagged_columns(const std::vector<float>& front, bool& stray) {
  std::vector<int> out;
  stray = false;
  for (int x = 0; x < kW; ++x) {
    int n = 0;
    for (int y = 0; y < kH; ++y) n += front[static_cast<std::size_t>(y) * kW + x] > 0;
    if (n == kH)
      out.push_back(x);
    else if (n > 0)
      stray = true;
  }
  return out;
}

TEST(MixedPixels, OutlineOfABarInFrontOfAWall) {
  // Wall at 1000 mm, bar at 700 mm in columns 18-21, its outline columns 17 and 22 mixed
  // (850 and 930 mm: between the two, clear of both).
  const auto cloud = columns([](int x) {
    if (x == 17) return 850.0;
    if (x == 22) return 930.0;
    return x >= 18 && x <= 21 ? 700.0 : 1000.0;
  });
  bool stray = true;
  const std::vector<float> front = mixed_pixels(cloud, kNoise5);
  EXPECT_EQ(flagged_columns(front, stray), (std::vector<int>{17, 22}));
  EXPECT_FALSE(stray);
  // The surface in front of both is the bar's.
  EXPECT_FLOAT_EQ(front[5 * kW + 17], 700.0f);
  EXPECT_FLOAT_EQ(front[5 * kW + 22], 700.0f);
}

TEST(MixedPixels, CleanStepAndSteepPlaneKeepEveryPixel) {
  const auto step = columns([](int x) { return x < 20 ? 700.0 : 1000.0; });
  for (float f : mixed_pixels(step, kNoise5)) ASSERT_EQ(f, 0.0f);
  // 30 mm per column: neighbours 60 mm apart (a jump by size), the slope going on beyond;
  // within two pixels of the image border the surface beyond is unknown and a jump assumed.
  const auto steep = columns([](int x) { return 600.0 + 30.0 * x; });
  const std::vector<float> front = mixed_pixels(steep, kNoise5);
  for (int y = 2; y < kH - 2; ++y) {
    for (int x = 2; x < kW - 2; ++x) {
      ASSERT_EQ(front[static_cast<std::size_t>(y) * kW + x], 0.0f) << x << "," << y;
    }
  }
}

TEST(MixedPixels, ClearanceFollowsTheNoiseOfAveragedPixels) {
  // The outline pixel 8 mm behind the bar: within 2 sigma of one frame (5 mm), clear of the
  // mean of four (2.5 mm).
  const auto cloud = columns([](int x) {
    if (x == 17) return 708.0;
    return x >= 18 && x <= 21 ? 700.0 : 1000.0;
  });
  bool stray = true;
  EXPECT_TRUE(flagged_columns(mixed_pixels(cloud, kNoise5), stray).empty());
  EXPECT_FALSE(stray);
  const std::vector<std::uint8_t> four(cloud.points.size(), 4);
  EXPECT_EQ(flagged_columns(mixed_pixels(cloud, kNoise5, {}, four), stray), (std::vector<int>{17}));
  EXPECT_FALSE(stray);
}

TEST(MixedPixels, MoveToFrontPutsThemOnTheSurfaceInFront) {
  auto cloud = columns([](int x) { return x == 5 ? 850.0 : (x < 5 ? 700.0 : 1000.0); });
  const camera::OrganizedCloud before = cloud;
  EXPECT_EQ(move_to_front(cloud, mixed_pixels(cloud, kNoise5)), static_cast<std::size_t>(kH));
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kW + x;
      if (x == 5) {
        EXPECT_FLOAT_EQ(cloud.points[i].z(), 700.0f);
        // Along its ray: the image position is kept.
        EXPECT_NEAR(cloud.points[i].x() / cloud.points[i].z(),
                    before.points[i].x() / before.points[i].z(), 1e-6);
      } else {
        EXPECT_EQ(cloud.points[i], before.points[i]);
      }
    }
  }
}

}  // namespace
}  // namespace tofnav::pose
