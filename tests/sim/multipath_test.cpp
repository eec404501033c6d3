// Multipath, one diffuse bounce, against closed forms computed here by quadrature over the
// analytic surfaces: the pixel measures direct x (1 + R) with
//   R = [integral rho_1 (cos t_1 / d_1^2) / pi x cos t_1' cos t_2' / r^2 exp(j k e) dA_1]
//       / (cos t_2 / d_2^2),  e = (d_1 + r - d_2) / 2,
// the two-path phasor sum (direct + indirect), so the radial bias is arg(1 + R) / k.
// - A corner of two walls (one frequency, so the bias is exactly that closed form).
// - A hemisphere seen from its opening (the cup): its bottom moves away from the camera.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <numeric>

#include "analytic.hpp"

namespace tofnav::sim::test {
namespace {

using Eigen::Vector3d;
constexpr double kC = 2.99792458e11;  // mm/s

double k_of(double mhz) {
  return 4 * std::numbers::pi * mhz * 1e6 / kC;
}

struct Pixel {
  int u = 0, v = 0;
  Vector3d p2, n2;  // surface point and its normal facing the camera
};

// The closed form's R at a surface point P2 (normal n2) from surface samples (point, normal,
// area) of albedo rho.
struct Patch {
  Vector3d p, n;
  double area;
};
std::complex<double> closed_form_ratio(const Pixel& px, const std::vector<Patch>& patches,
                                       double rho, double k, double min_gap) {
  const double d2 = px.p2.norm();
  const double cos2 = std::abs(px.n2.dot(px.p2.normalized()));
  std::complex<double> sum = 0;
  for (const Patch& q : patches) {
    const Vector3d r = px.p2 - q.p;
    const double r12 = r.norm();
    Vector3d n1 = q.n.dot(r) > 0 ? q.n : Vector3d(-q.n);  // facing P2
    const double d1 = q.p.norm();
    const double cos1 = n1.dot(-q.p) / d1;  // the source at the origin
    const double cos1p = n1.dot(r) / r12;
    Vector3d n2 = px.n2.dot(-r) > 0 ? px.n2 : Vector3d(-px.n2);  // facing P1
    const double cos2p = n2.dot(-r) / r12;
    if (cos1 <= 0 || cos1p <= 0 || cos2p <= 0) continue;
    const double e = 0.5 * (d1 + r12 - d2);
    if (e < min_gap) continue;
    const double irradiance =
        rho * cos1 / (d1 * d1) / std::numbers::pi * cos1p * cos2p / (r12 * r12) * q.area;
    sum += irradiance * std::polar(1.0, k * e);
  }
  return sum / (cos2 / (d2 * d2));
}

// Depth (z) at one pixel with and without multipath; the preset reduced to one frequency
// `mhz` (0 = the preset's own frequencies).
std::pair<double, double> render_pixel(const Scene& scene, int u, int v, double mhz, int samples) {
  ToFPreset p = preset_or_die("azure-nfov");
  if (mhz > 0) p.frequencies_mhz = {mhz};
  RenderOptions o = ideal(1);
  o.roi = Eigen::AlignedBox2i(Eigen::Vector2i(u, v), Eigen::Vector2i(u, v));
  const double clean = Renderer(scene, p, o).render(0).tof.depth_mm(u, v);
  o.artefacts.multipath = true;
  o.multipath.grid_step_px = 1;
  o.multipath.samples = samples;
  const double with = Renderer(scene, p, o).render(0).tof.depth_mm(u, v);
  return {clean, with};
}

Eigen::Isometry3d frame_of(const Vector3d& x, const Vector3d& y, const Vector3d& origin) {
  Eigen::Matrix3d r;
  r.col(0) = x.normalized();
  r.col(1) = y.normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  return pose_of(r, origin);
}

// Two 400 x 800 mm walls of albedo 0.6 meeting at 90 deg along a vertical edge 800 mm in front
// of the camera, each at 45 deg to the line of sight.
constexpr double kWallAlbedo = 0.6;
const Vector3d kEdge(0, 0, 800);
const Vector3d kDirA = Vector3d(-1, 0, -1).normalized(), kDirB = Vector3d(1, 0, -1).normalized();

Scene corner_scene() {
  Scene s;
  s.name = "corner";
  s.frames = 1;
  s.camera.base = Trajectory::fixed(Eigen::Isometry3d::Identity());
  SceneObject a = flat("wall_a", 400, 800, kWallAlbedo);
  a.pose = Trajectory::fixed(frame_of(kDirA, Vector3d::UnitY(), kEdge + 200 * kDirA));
  SceneObject b = flat("wall_b", 400, 800, kWallAlbedo);
  b.pose = Trajectory::fixed(frame_of(kDirB, Vector3d::UnitY(), kEdge + 200 * kDirB));
  s.objects.push_back(std::move(a));
  s.objects.push_back(std::move(b));
  return s;
}

class CornerMultipath : public ::testing::TestWithParam<double> {};

TEST_P(CornerMultipath, BiasesDepthAsTheClosedFormTwoPathPhasorSum) {
  const double mhz = GetParam(), k = k_of(mhz);
  const camera::PinholeCamera cam = preset_or_die("azure-nfov").depth;
  for (const double s_mm : {40.0, 120.0, 300.0}) {  // on wall A, from the edge
    const Vector3d target = kEdge + s_mm * kDirA;
    Pixel px;
    px.u = static_cast<int>(std::lround(cam.cx + cam.fx * target.x() / target.z()));
    px.v = static_cast<int>(std::lround(cam.cy));
    const Vector3d ray((px.u - cam.cx) / cam.fx, (px.v - cam.cy) / cam.fy, 1);
    px.n2 = Vector3d(1, 0, -1).normalized();
    px.p2 = ray * (px.n2.dot(kEdge) / px.n2.dot(ray));
    std::vector<Patch> wall_b;
    const double cell = 2.0;
    for (double s = cell / 2; s < 400; s += cell) {
      for (double y = -400 + cell / 2; y < 400; y += cell) {
        wall_b.push_back({kEdge + s * kDirB + y * Vector3d::UnitY(), Vector3d(1, 0, 1).normalized(),
                          cell * cell});
      }
    }
    const std::complex<double> r =
        closed_form_ratio(px, wall_b, kWallAlbedo, k, MultipathParams{}.min_gap_mm);
    const double expected = std::arg(1.0 + r) / k / ray.norm();
    const auto [clean, with] = render_pixel(corner_scene(), px.u, px.v, mhz, 4096);
    std::printf(
        "[ corner %.0f MHz ] %3.0f mm from the edge: |R| %.3f, bias %.3f mm "
        "(closed form %.3f mm)\n",
        mhz, s_mm, std::abs(r), with - clean, expected);
    EXPECT_NEAR(clean, px.p2.z(), 0.01);
    EXPECT_NEAR(with - clean, expected, 0.03 * std::abs(expected) + 0.05);
    EXPECT_GT(with - clean, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Frequencies, CornerMultipath, ::testing::Values(20.0, 200.0));

// A hemispherical bowl of radius 60 mm, albedo 0.6, opening towards the camera, rim plane
// 700 mm away (the bottom at 760 mm).
constexpr double kBowlRadius = 60, kBowlRim = 700, kBowlAlbedo = 0.6;

Scene bowl_scene() {
  std::vector<Eigen::Vector2d> profile;
  for (int i = 0; i <= 64; ++i) {
    const double a = 0.5 * std::numbers::pi * i / 64;
    profile.emplace_back(kBowlRadius * std::sin(a), -kBowlRadius * std::cos(a));
  }
  SceneObject bowl;
  bowl.name = "bowl";
  bowl.parts.push_back({std::make_shared<geometry::Mesh>(lathe(profile, 192)),
                        Material{kBowlAlbedo, {0.6, 0.6, 0.6}, false}});
  // Object +Z (out of the opening) towards the camera.
  bowl.pose = Trajectory::fixed(
      pose_of(Eigen::AngleAxisd(std::numbers::pi, Vector3d::UnitX()).toRotationMatrix(),
              Vector3d(0, 0, kBowlRim)));
  Scene s;
  s.name = "bowl";
  s.frames = 1;
  s.camera.base = Trajectory::fixed(Eigen::Isometry3d::Identity());
  s.objects.push_back(std::move(bowl));
  return s;
}

TEST(BowlMultipath, BiasesTheBottomAwayFromTheCameraAsTheClosedFormSays) {
  const camera::PinholeCamera cam = preset_or_die("azure-nfov").depth;
  const Vector3d centre(0, 0, kBowlRim);
  Pixel px;
  px.u = static_cast<int>(cam.cx);
  px.v = static_cast<int>(cam.cy);
  const Vector3d ray = Vector3d((px.u - cam.cx) / cam.fx, (px.v - cam.cy) / cam.fy, 1);
  const Vector3d dir = ray.normalized();
  const double b = dir.dot(centre);
  const double t = b + std::sqrt(b * b - centre.squaredNorm() + kBowlRadius * kBowlRadius);
  px.p2 = t * dir;
  px.n2 = (centre - px.p2).normalized();
  std::vector<Patch> inside;
  const int rings = 300, sectors = 600;
  for (int i = 0; i < rings; ++i) {
    const double beta = 0.5 * std::numbers::pi * (i + 0.5) / rings;
    for (int j = 0; j < sectors; ++j) {
      const double phi = 2 * std::numbers::pi * (j + 0.5) / sectors;
      const Vector3d n(std::sin(beta) * std::cos(phi), std::sin(beta) * std::sin(phi),
                       std::cos(beta));
      const double area = kBowlRadius * kBowlRadius * std::sin(beta) *
                          (0.5 * std::numbers::pi / rings) * (2 * std::numbers::pi / sectors);
      inside.push_back({centre + kBowlRadius * n, -n, area});
    }
  }
  for (const double mhz : {20.0, 200.0}) {
    const double k = k_of(mhz);
    const std::complex<double> r =
        closed_form_ratio(px, inside, kBowlAlbedo, k, MultipathParams{}.min_gap_mm);
    const double expected = std::arg(1.0 + r) / k / ray.norm();
    const auto [clean, with] = render_pixel(bowl_scene(), px.u, px.v, mhz, 4096);
    std::printf(
        "[ bowl %.0f MHz ] bottom at %.2f mm: |R| %.3f, bias %+.3f mm (closed form "
        "%+.3f mm)\n",
        mhz, clean, std::abs(r), with - clean, expected);
    EXPECT_GT(with - clean, 0.5);
    EXPECT_NEAR(with - clean, expected, 0.05 * expected + 0.05);
  }
  // The preset's own three frequencies, unwrapped as the sensor does: still away.
  const auto [clean, with] = render_pixel(bowl_scene(), px.u, px.v, 0, 1024);
  std::printf("[ bowl azure-nfov 200/160/35 MHz ] bias %+.3f mm\n", with - clean);
  EXPECT_GT(with - clean, 0.5);
}

// The corner as one object of two parts, wall B retro-reflective (marker sheeting; gain 1, so
// it does not saturate): a retro-reflector returns the light it receives along its way in, so
// wall A's light falling on B goes back to A, never to the camera (Born and Wolf's corner cube;
// the same reason B lights nothing on A). Depth along a row of B from the edge (pixels whose
// sub-samples and interpolation nodes reach wall A too) to 300 mm out, on the coarse grid.
std::vector<std::pair<double, double>> retro_wall_row(int grid_step_px) {
  Scene s = corner_scene();
  SceneObject corner;
  corner.name = "corner";
  for (const SceneObject& wall : s.objects) {
    auto mesh = std::make_shared<geometry::Mesh>();
    append(*mesh, *wall.parts.front().mesh, wall.pose.at(0));
    corner.parts.push_back({mesh, wall.parts.front().material});
  }
  corner.parts.back().material.retro_reflective = true;
  corner.pose = Trajectory::fixed(Eigen::Isometry3d::Identity());
  s.objects = {corner};
  ToFPreset p = preset_or_die("azure-nfov");
  p.retro_gain = 1;
  const camera::PinholeCamera& cam = p.depth;
  const Vector3d near_edge = kEdge + 2.0 * kDirB, far = kEdge + 300.0 * kDirB;
  const int u0 = static_cast<int>(std::lround(cam.cx + cam.fx * near_edge.x() / near_edge.z()));
  const int u1 = static_cast<int>(std::lround(cam.cx + cam.fx * far.x() / far.z()));
  const int v = static_cast<int>(cam.cy);
  RenderOptions o = ideal(3);
  o.roi = Eigen::AlignedBox2i(Eigen::Vector2i(u0 - 16, v - 16), Eigen::Vector2i(u1 + 16, v + 16));
  const ToFImage clean = Renderer(s, p, o).render(0).tof;
  o.artefacts.multipath = true;
  o.multipath.grid_step_px = grid_step_px;
  o.multipath.samples = 1024;
  const ToFImage with = Renderer(s, p, o).render(0).tof;
  std::vector<std::pair<double, double>> row;
  for (int u = u0; u <= u1; ++u) row.emplace_back(clean.depth_mm(u, v), with.depth_mm(u, v));
  return row;
}

TEST(Multipath, LeavesARetroReflectorsDepthAlone) {
  for (const int step : {1, 8}) {
    int measured = 0;
    double worst = 0;
    for (const auto& [clean, with] : retro_wall_row(step)) {
      if (!(clean > 0) || !(with > 0)) continue;
      ++measured;
      worst = std::max(worst, std::abs(with - clean));
    }
    std::printf("[ retro wall, grid %d px ] %d pixels, largest multipath bias %.4f mm\n", step,
                measured, worst);
    EXPECT_GT(measured, 50);
    EXPECT_LT(worst, 1e-3);
  }
}

// Multipath is a function of the geometry: a still corner, rendered without noise, measures the
// same biased depth in every frame (the Monte Carlo estimate is not drawn afresh per frame,
// which would add a temporal noise no sensor shows).
TEST(Multipath, GivesAStillSceneTheSameDepthEveryFrame) {
  Scene s = corner_scene();
  s.frames = 3;
  const ToFPreset p = preset_or_die("azure-nfov");
  const camera::PinholeCamera& cam = p.depth;
  const Vector3d on_a = kEdge + 120.0 * kDirA;
  const int u = static_cast<int>(std::lround(cam.cx + cam.fx * on_a.x() / on_a.z()));
  const int v = static_cast<int>(cam.cy);
  RenderOptions o = ideal(1);
  o.roi = Eigen::AlignedBox2i(Eigen::Vector2i(u - 20, v - 20), Eigen::Vector2i(u + 20, v + 20));
  const double clean = Renderer(s, p, o).render(0).tof.depth_mm(u, v);
  o.artefacts.multipath = true;
  o.multipath.samples = 16;  // a noisy estimate: frames drawn afresh would differ by mm
  Renderer r(s, p, o);
  std::vector<ToFImage> frames;
  for (int f = 0; f < s.frames; ++f) frames.push_back(r.render(f).tof);
  std::printf("[ still corner ] multipath bias %+.3f mm at frame 0\n",
              frames[0].depth_mm(u, v) - clean);
  EXPECT_GT(frames[0].depth_mm(u, v) - clean, 1.0);
  int compared = 0;
  for (int y = v - 20; y <= v + 20; ++y) {
    for (int x = u - 20; x <= u + 20; ++x) {
      for (int f = 1; f < s.frames; ++f) {
        EXPECT_EQ(frames[f].depth_mm(x, y), frames[0].depth_mm(x, y)) << x << ", " << y;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 2 * 41 * 41);
}

TEST(Multipath, LeavesAFlatPlaneAloneAndIsOffByDefault) {
  // A single plane cannot light itself: no indirect return, the same depth.
  const Scene plane = plane_scene(700, 20 * kDeg);
  const camera::PinholeCamera cam = preset_or_die("azure-nfov").depth;
  const auto [clean, with] =
      render_pixel(plane, static_cast<int>(cam.cx), static_cast<int>(cam.cy), 0, 256);
  EXPECT_EQ(clean, with);
  EXPECT_FALSE(RenderOptions{}.artefacts.multipath);
}

// A bar of radius 12 mm lying 40 mm in front of a wall of albedo 0.6 (the shaft over the
// drapes): its pixels near the silhouette see the wall at grazing incidence, so their indirect
// ratio is many times the frontal pixels'. The coarse grid must interpolate the light falling on
// the bar (smooth), not that ratio, or a frontal pixel takes a grazing node's bias. Depth rows
// across the bar with grid 8 against grid 1 (every pixel its own estimate), 1024 samples.
TEST(Multipath, TheCoarseGridGivesAFrontalPixelItsOwnRatioNotAGrazingNeighbours) {
  constexpr double kBar = 12, kBarZ = 700, kWallZ = kBarZ + kBar + 40;
  Scene s;
  s.name = "bar";
  s.frames = 1;
  s.camera.base = Trajectory::fixed(Eigen::Isometry3d::Identity());
  SceneObject wall = flat("wall", 800, 800, 0.6);
  wall.pose = Trajectory::fixed(plane_pose(kWallZ, 0));
  SceneObject bar;
  bar.name = "bar";
  const std::vector<Eigen::Vector2d> profile{{0, -150}, {kBar, -150}, {kBar, 150}, {0, 150}};
  bar.parts.push_back({std::make_shared<geometry::Mesh>(lathe(profile, 96)),
                       Material{0.6, {0.6, 0.6, 0.6}, false}});
  bar.pose = Trajectory::fixed(
      pose_of(Eigen::AngleAxisd(0.5 * std::numbers::pi, Vector3d::UnitY()).toRotationMatrix(),
              Vector3d(0, 0, kBarZ)));
  s.objects = {wall, bar};
  const ToFPreset p = preset_or_die("azure-nfov");
  const camera::PinholeCamera& cam = p.depth;
  const int u0 = static_cast<int>(cam.cx) - 40, u1 = u0 + 80;
  const int v0 = static_cast<int>(cam.cy) - 24, v1 = v0 + 48;
  RenderOptions o = ideal(3);
  o.roi = Eigen::AlignedBox2i(Eigen::Vector2i(u0, v0), Eigen::Vector2i(u1, v1));
  const ToFImage clean = Renderer(s, p, o).render(0).tof;
  o.artefacts.multipath = true;
  o.multipath.samples = 1024;
  // Biases of the bar's frontal pixels (within half its radius of its centre line) or of its
  // flanks (the rest).
  auto biases = [&](int step, bool frontal) {
    o.multipath.grid_step_px = step;
    const ToFImage with = Renderer(s, p, o).render(0).tof;
    std::vector<double> out;
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const double y_mm = (v - cam.cy) / cam.fy * clean.depth_mm(u, v);
        if (clean.mask(u, v) != 2 || (std::abs(y_mm) <= 0.5 * kBar) != frontal) continue;
        if (with.depth_mm(u, v) > 0) out.push_back(with.depth_mm(u, v) - clean.depth_mm(u, v));
      }
    }
    return out;
  };
  const std::vector<double> fine = biases(1, true), coarse = biases(8, true);
  const std::vector<double> flanks = biases(1, false);
  const double flank_mean = std::accumulate(flanks.begin(), flanks.end(), 0.0) /
                            static_cast<double>(std::max<std::size_t>(flanks.size(), 1));
  ASSERT_EQ(fine.size(), coarse.size());
  ASSERT_GT(fine.size(), 200u);
  double fine_mean = 0, worst = 0;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    fine_mean += fine[i] / static_cast<double>(fine.size());
    worst = std::max(worst, std::abs(coarse[i] - fine[i]));
  }
  std::printf(
      "[ bar over a wall ] %zu frontal pixels: bias %.2f mm (grid 1), grid 8 off by at "
      "most %.2f mm; %zu flank pixels: bias %.2f mm\n",
      fine.size(), fine_mean, worst, flanks.size(), flank_mean);
  EXPECT_GT(fine_mean, 0.2);               // the wall lights the bar's front a little
  EXPECT_GT(flank_mean, 4.0 * fine_mean);  // and its flanks, which face it, much more
  EXPECT_LT(worst, 0.25 * fine_mean + 0.3);
}

}  // namespace
}  // namespace tofnav::sim::test
