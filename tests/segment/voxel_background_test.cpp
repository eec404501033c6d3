#include "segment/voxel_background.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "geometry/rotation.hpp"
#include "scene.hpp"

namespace tofnav::segment {
namespace {

using test::render;
using test::ScenePlane;
using test::SceneSphere;

const camera::PinholeCamera kCam = camera::PinholeCamera::from_fov(160, 120, 70, 55);

// The reference frame is the world frame here; the camera orbits the scene by a few degrees
// and translates, like a handheld camera.
Eigen::Isometry3d camera_pose(int k) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const double a = 0.04 * std::sin(0.7 * k), b = 0.03 * std::cos(0.45 * k);
  t.linear() = geometry::so3_exp(Eigen::Vector3d(b, a, 0.01 * k));
  t.translation() = Eigen::Vector3d(30 * std::sin(0.3 * k), 20 * std::cos(0.2 * k), 5.0 * k);
  return t;
}

TEST(VoxelBackground, StaticSceneIsBackgroundFromNewViewpointsAndNewObjectsAreNot) {
  const std::vector<ScenePlane> planes{{Eigen::Vector3d(0, 0, -1), -1000, Rgb8{}, 1}};
  const std::vector<SceneSphere> anatomy{{Eigen::Vector3d(0, 60, 900), 80, Rgb8{}, 2}};
  ReferenceVoxelBackground bg;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Isometry3d pose = camera_pose(k);
    const auto r = render(kCam, pose, planes, anatomy, 1.5, 10 + k);
    bg.learn(camera::backproject(r.depth, camera::RayTable(kCam)), kCam, pose);
  }
  EXPECT_GT(bg.background_voxel_count(), 500u);
  // A viewpoint not learnt, with an instrument (id 3) in front of the anatomy.
  const Eigen::Isometry3d pose = camera_pose(27);
  std::vector<SceneSphere> scene = anatomy;
  scene.push_back({Eigen::Vector3d(-60, -40, 750), 40, Rgb8{}, 3});
  const auto r = render(kCam, pose, planes, scene, 1.5, 99);
  const Image8 fg = bg.foreground(camera::backproject(r.depth, camera::RayTable(kCam)), pose);
  int tool = 0, tool_fg = 0, static_px = 0, static_fg = 0;
  for (std::size_t i = 0; i < fg.size(); ++i) {
    if (r.ids.pixels[i] == 3) ++tool, tool_fg += fg.pixels[i] != 0;
    if (r.ids.pixels[i] == 1 || r.ids.pixels[i] == 2) ++static_px, static_fg += fg.pixels[i] != 0;
  }
  ASSERT_GT(tool, 100);
  EXPECT_GT(double(tool_fg) / tool, 0.95);
  EXPECT_LT(double(static_fg) / static_px, 0.02);
}

TEST(VoxelBackground, MovingObjectIsNotLearntAsBackground) {
  const std::vector<ScenePlane> planes{{Eigen::Vector3d(0, 0, -1), -1000, Rgb8{}, 1}};
  ReferenceVoxelBackground bg;
  for (int k = 0; k < 30; ++k) {
    const Eigen::Isometry3d pose = camera_pose(k);
    // An instrument moving through the scene while learning (not excluded).
    const std::vector<SceneSphere> moving{{Eigen::Vector3d(-150 + 10 * k, 0, 700), 30, Rgb8{}, 3}};
    const auto r = render(kCam, pose, planes, moving, 1.5, 50 + k);
    bg.learn(camera::backproject(r.depth, camera::RayTable(kCam)), kCam, pose);
  }
  const Eigen::Isometry3d pose = camera_pose(31);
  const std::vector<SceneSphere> here{{Eigen::Vector3d(-10, 0, 700), 30, Rgb8{}, 3}};
  const auto r = render(kCam, pose, planes, here, 1.5, 7);
  const Image8 fg = bg.foreground(camera::backproject(r.depth, camera::RayTable(kCam)), pose);
  int tool = 0, tool_fg = 0;
  for (std::size_t i = 0; i < fg.size(); ++i)
    if (r.ids.pixels[i] == 3) ++tool, tool_fg += fg.pixels[i] != 0;
  ASSERT_GT(tool, 50);
  EXPECT_GT(double(tool_fg) / tool, 0.9);
}

// A tiny camera (16 x 12 pixels) at the origin looking along +z, for the long-run tests: the
// reference frame is the camera frame.
const camera::PinholeCamera kTinyCam = camera::PinholeCamera::from_fov(16, 12, 70, 55);
const Eigen::Isometry3d kFixed = Eigen::Isometry3d::Identity();

// Share of the pixels with scene id `id` that the background calls foreground.
double foreground_share(const ReferenceVoxelBackground& bg, const test::Render& r, int id) {
  const Image8 fg = bg.foreground(camera::backproject(r.depth, camera::RayTable(kTinyCam)), kFixed);
  int n = 0, in_fg = 0;
  for (std::size_t i = 0; i < fg.size(); ++i)
    if (r.ids.pixels[i] == id) ++n, in_fg += fg.pixels[i] != 0;
  return n > 0 ? double(in_fg) / n : -1.0;
}

TEST(VoxelBackground, ASurfaceStaticForLongerThanTheCountsHoldStopsBeingBackgroundWhenItLeaves) {
  // A drape (id 1, 505 mm away: mid-voxel) in front of the wall (id 2) for 70 000 learnt
  // frames, more than the 16-bit counts hold; then the drape is taken away.
  const ScenePlane drape{Eigen::Vector3d(0, 0, -1), -505, Rgb8{}, 1};
  const ScenePlane wall{Eigen::Vector3d(0, 0, -1), -1005, Rgb8{}, 2};
  const camera::RayTable rays(kTinyCam);
  ReferenceVoxelBackground bg;
  for (int k = 0; k < 70000; ++k)
    bg.learn(camera::backproject(render(kTinyCam, kFixed, {drape, wall}, {}, 1.5, k).depth, rays),
             kTinyCam, kFixed);
  const auto with_drape = render(kTinyCam, kFixed, {drape, wall}, {}, 1.5, 1u << 30);
  ASSERT_LT(foreground_share(bg, with_drape, 1), 0.05);  // learnt as static
  const int window = VoxelBackgroundParams{}.count_window;
  for (int k = 0; k < 2 * window; ++k)
    bg.learn(camera::backproject(render(kTinyCam, kFixed, {wall}, {}, 1.5, 100000 + k).depth, rays),
             kTinyCam, kFixed);
  // Something at the drape's old place is foreground again; the wall behind it is static now.
  EXPECT_GT(foreground_share(bg, with_drape, 1), 0.95);
  const auto wall_only = render(kTinyCam, kFixed, {wall}, {}, 1.5, 1u << 31);
  EXPECT_LT(foreground_share(bg, wall_only, 2), 0.05);
}

// A blob (id 3) at a random place in front of the camera.
std::vector<SceneSphere> random_blob(const Eigen::Isometry3d& camera_to_reference,
                                     std::mt19937& rng) {
  std::uniform_real_distribution<double> x(-250, 250), y(-180, 180), z(450, 850);
  return {{camera_to_reference * Eigen::Vector3d(x(rng), y(rng), z(rng)), 60, Rgb8{}, 3}};
}

int pixels_of(const test::Render& r, int id) {
  return int(std::count(r.ids.pixels.begin(), r.ids.pixels.end(), std::uint8_t(id)));
}

/// The foreground share of a sphere (id 3, an instrument held still) in front of a wall (id 2)
/// after `held_frames` learnt frames with it, the wall alone learnt for 20 frames before; 200 mm
/// clear of the wall (no shared cover).
double held_still_share(const VoxelBackgroundParams& params, int held_frames) {
  const ScenePlane wall{Eigen::Vector3d(0, 0, -1), -1005, Rgb8{}, 2};
  const std::vector<SceneSphere> held{{Eigen::Vector3d(0, 0, 600), 200, Rgb8{}, 3}};
  const camera::RayTable rays(kTinyCam);
  ReferenceVoxelBackground bg(params);
  int frame = 0;
  const auto learn = [&](const std::vector<SceneSphere>& spheres) {
    bg.learn(
        camera::backproject(render(kTinyCam, kFixed, {wall}, spheres, 1.5, frame++).depth, rays),
        kTinyCam, kFixed);
  };
  while (frame < 20) learn({});
  const auto wall_only = render(kTinyCam, kFixed, {wall}, {}, 1.5, 1u << 30);
  EXPECT_LT(foreground_share(bg, wall_only, 2), 0.05);
  for (int k = 0; k < held_frames; ++k) learn(held);
  const auto with_it = render(kTinyCam, kFixed, {wall}, held, 1.5, 1u << 31);
  EXPECT_GT(pixels_of(with_it, 3), 40);
  return foreground_share(bg, with_it, 3);
}

TEST(VoxelBackground, WhatArrivesAfterTheStartAndStaysStillNeedsTheLaterHits) {
  const VoxelBackgroundParams params;
  const int later = params.later_min_hits;
  EXPECT_GT(held_still_share(params, later - 1), 0.95);
  EXPECT_LT(held_still_share(params, 2 * later), 0.05);
  // Counted as the start (the rule before later_min_hits), it was static scene within
  // 2 x min_hits frames.
  VoxelBackgroundParams all_start = params;
  all_start.start_frames = 1 << 30;
  ASSERT_LT(2 * params.min_hits, later - 1);
  EXPECT_LT(held_still_share(all_start, 2 * params.min_hits), 0.05);
}

TEST(VoxelBackground, TransientSurfacesAreEvictedSoTheVoxelCountStaysBounded) {
  // A blob at a new random place in each of 20 000 learnt frames, seen by a camera that
  // moves by up to 10 voxels between frames: every frame adds voxels no later frame hits.
  VoxelBackgroundParams params;
  params.evict_after = 64;
  ReferenceVoxelBackground bg(params);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> shift(-100, 100);
  int max_blob_px = 0;
  std::size_t max_voxels = 0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(shift(rng), shift(rng), shift(rng));
    const auto r = render(kTinyCam, pose, {}, random_blob(pose, rng), 1.5, k);
    max_blob_px = std::max(max_blob_px, pixels_of(r, 3));
    bg.learn(camera::backproject(r.depth, camera::RayTable(kTinyCam)), kTinyCam, pose);
    max_voxels = std::max(max_voxels, bg.voxel_count());
  }
  // At most one voxel per blob pixel in each of the frames not older than evict_after.
  const std::size_t bound = std::size_t(params.evict_after + 1) * std::size_t(max_blob_px);
  ASSERT_GT(max_blob_px, 0);
  EXPECT_LE(max_voxels, bound);
  EXPECT_EQ(bg.background_voxel_count(), 0u);
  std::printf("voxels at most %zu (bound %zu, blob up to %d px)\n", max_voxels, bound, max_blob_px);
}

TEST(VoxelBackground, BeyondTheCapTransientVoxelsAreDroppedAndTheStaticSceneKept) {
  // No eviction by age: only the cap bounds the blob's voxels in front of a static wall.
  const ScenePlane wall{Eigen::Vector3d(0, 0, -1), -1005, Rgb8{}, 2};
  VoxelBackgroundParams params;
  params.evict_after = 1 << 30;
  params.max_voxels = 1000;
  ReferenceVoxelBackground bg(params);
  const camera::RayTable rays(kTinyCam);
  std::mt19937 rng(11);
  std::size_t max_voxels = 0;
  for (int k = 0; k < 3000; ++k) {
    const auto r = render(kTinyCam, kFixed, {wall}, random_blob(kFixed, rng), 1.5, k);
    bg.learn(camera::backproject(r.depth, rays), kTinyCam, kFixed);
    max_voxels = std::max(max_voxels, bg.voxel_count());
  }
  EXPECT_LE(max_voxels, params.max_voxels);
  EXPECT_GT(bg.voxel_count(), params.max_voxels / 2);  // dropped down to 7/8, not emptied
  EXPECT_LT(foreground_share(bg, render(kTinyCam, kFixed, {wall}, {}, 1.5, 1u << 30), 2), 0.05);
}

}  // namespace
}  // namespace tofnav::segment
