// drf::AnchorCheck on an analytic scene: a bumpy surface 600 mm in front of a pinhole camera,
// the DRF at its centre. A knock is the DRF's pose changing while the surface stays; an
// instrument is a plate 8 mm in front of the surface (inside the residual gate) sliding over it.
#include <cmath>
#include <optional>

#include <gtest/gtest.h>

#include "drf/anchor_check.hpp"

namespace tofnav::drf {
namespace {

camera::PinholeCamera test_camera() {
  camera::PinholeCamera c;
  c.width = 320;
  c.height = 288;
  c.fx = c.fy = 250;
  c.cx = 159.5;
  c.cy = 143.5;
  return c;
}

/// Depth of the surface along pixel (u, v)'s ray (bumps of 12 mm, so that every motion shows).
double surface_z(int u, int v) {
  return 600 + 12 * std::sin(u / 9.0) * std::cos(v / 7.0) + 0.05 * (u - 160);
}

struct Plate {
  int x0, y0, size;  ///< pixel square
};

/// The scene's cloud, with the plate (if any) 8 mm in front of the surface.
camera::OrganizedCloud scene(const camera::PinholeCamera& c, const std::optional<Plate>& plate) {
  camera::OrganizedCloud cloud;
  cloud.width = c.width;
  cloud.height = c.height;
  cloud.points.resize(static_cast<std::size_t>(c.width) * c.height);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      double z = surface_z(u, v);
      if (plate && u >= plate->x0 && u < plate->x0 + plate->size && v >= plate->y0 &&
          v < plate->y0 + plate->size)
        z -= 8;
      const Eigen::Vector3d p((u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z);
      cloud.points[static_cast<std::size_t>(v) * c.width + u] = p.cast<float>();
    }
  return cloud;
}

Image8 mask_of(const camera::PinholeCamera& c, const Plate& plate, int margin) {
  Image8 m(c.width, c.height);
  for (int v = plate.y0 - margin; v < plate.y0 + plate.size + margin; ++v)
    for (int u = plate.x0 - margin; u < plate.x0 + plate.size + margin; ++u)
      if (m.contains(u, v)) m(u, v) = 255;
  return m;
}

Eigen::Isometry3d drf_pose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0, 0, 590);
  return t;
}

TEST(AnchorCheck, AStillSceneIsWatchedAndNeverSuspect) {
  const auto c = test_camera();
  const auto cloud = scene(c, std::nullopt);
  AnchorCheck check;
  AnchorResult r;
  for (int i = 0; i < 30; ++i) {
    r = check.update(cloud, c, drf_pose());
    EXPECT_NE(r.state, AnchorState::suspect) << "frame " << i;
    EXPECT_NE(r.state, AnchorState::moved) << "frame " << i;
  }
  EXPECT_EQ(r.state, AnchorState::watching);
  EXPECT_TRUE(r.checked);
  EXPECT_LT(r.frame_shift_mm, 0.05);
}

TEST(AnchorCheck, AKnockIsSuspectInItsFirstFrameAndMovedOnceConfirmed) {
  const auto c = test_camera();
  const auto cloud = scene(c, std::nullopt);
  AnchorCheck check;
  for (int i = 0; i < 20; ++i)
    ASSERT_NE(check.update(cloud, c, drf_pose()).state, AnchorState::suspect);
  // The DRF knocked 5 mm sideways and 3 deg about its x axis; the bone stays.
  Eigen::Isometry3d knocked = drf_pose();
  knocked.translate(Eigen::Vector3d(4, 0, 3));
  knocked.rotate(Eigen::AngleAxisd(3 * std::acos(-1.0) / 180, Eigen::Vector3d::UnitX()));
  const AnchorResult first = check.update(cloud, c, knocked);
  EXPECT_EQ(first.state, AnchorState::suspect) << "the knock's own frame is in doubt at once";
  EXPECT_GT(first.frame_shift_mm, 2.5);
  std::optional<int> moved_after;
  for (int i = 1; i < 8 && !moved_after; ++i) {
    const AnchorResult r = check.update(cloud, c, knocked);
    if (r.state == AnchorState::moved)
      moved_after = i;
    else
      EXPECT_EQ(r.state, AnchorState::suspect) << "frame " << i << " after the knock";
  }
  ASSERT_TRUE(moved_after) << "the knock is never confirmed";
  EXPECT_LE(*moved_after, 3);
}

TEST(AnchorCheck, TheFramesAfterTheDrfPoseJumpedAreSuspect) {
  const auto c = test_camera();
  const auto cloud = scene(c, std::nullopt);
  AnchorCheckParams p;
  p.doubt_after_jump_frames = 3;
  AnchorCheck check(p);
  for (int i = 0; i < 20; ++i)
    ASSERT_NE(check.update(cloud, c, drf_pose()).state, AnchorState::suspect);
  // Back where it was (an occlusion): no doubt.
  check.reference_unverified();
  EXPECT_EQ(check.update(cloud, c, drf_pose()).state, AnchorState::watching);
  // Back 1.5 mm away (the DRF's filter moving to where a knock put it): three frames in doubt.
  Eigen::Isometry3d moved = drf_pose();
  moved.translate(Eigen::Vector3d(1.5, 0, 0));
  check.reference_unverified();
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(check.update(cloud, c, moved).state, AnchorState::suspect) << "frame " << i;
  EXPECT_NE(check.update(cloud, c, moved).state, AnchorState::suspect);
}

// The instrument moving over the surface inside the gate reads as the surface moving unless its
// pixels are left out.
TEST(AnchorCheck, AnInstrumentSlidingOverTheSurfaceIsNoMotionWhenItsPixelsAreLeftOut) {
  const auto c = test_camera();
  const auto run = [&](bool exclude) {
    AnchorCheck check;
    double worst = 0;
    bool alarm = false;
    for (int i = 0; i < 40; ++i) {
      const Plate plate{30 + 3 * i, 50 + i, 90};
      const auto cloud = scene(c, plate);
      const Image8 mask = mask_of(c, plate, 4);
      const AnchorResult r = check.update(cloud, c, drf_pose(), exclude ? &mask : nullptr);
      worst = std::max(worst, r.frame_shift_mm);
      alarm = alarm || r.state == AnchorState::suspect || r.state == AnchorState::moved;
    }
    return std::pair{worst, alarm};
  };
  const auto [without, alarm_without] = run(false);
  const auto [with, alarm_with] = run(true);
  EXPECT_TRUE(alarm_without) << "the scene must be able to fool the check";
  EXPECT_LT(with, 0.25);  // the surface points in view change as the plate moves
  EXPECT_FALSE(alarm_with);
  std::printf(
      "[ sliding plate ] largest one-frame motion %.2f mm seen, %.3f mm left out; alarm "
      "%d / %d\n",
      without, with, alarm_without, alarm_with);
}

}  // namespace
}  // namespace tofnav::drf
