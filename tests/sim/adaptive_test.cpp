// Adaptive supersampling against the full n x n render of the same scene and seed (random noise
// off): the same valid pixels, the same mixed depth where the sub-samples were cast, and on the
// pixels that took their centre ray only a depth within a small fraction of the noise SD.
// (The time ratio is measured by bench_sim --benchmark_filter=Thr, not here.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "analytic.hpp"
#include "sim/simulator.hpp"
#include "sim/visibility.hpp"

namespace tofnav::sim::test {
namespace {

struct Comparison {
  int valid_full = 0, valid_adaptive = 0, valid_differ = 0;
  int centre_only = 0, supersampled = 0, mask_differ = 0;
  double interior_max_mm = 0, interior_max_sd = 0;  ///< |dz| on centre-only pixels
  std::vector<double> interior_sd;                  ///< |dz| / noise SD, centre-only pixels
  double edge_max_mm = 0;                           ///< |dz| on supersampled pixels
  double interior_p99_sd() const {
    if (interior_sd.empty()) return 0;
    std::vector<double> v = interior_sd;
    const auto k = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  }
};

void compare(const ToFImage& full, const ToFImage& adaptive, const ToFModel& model,
             Comparison& out) {
  for (int y = 0; y < full.depth_mm.height; ++y) {
    for (int x = 0; x < full.depth_mm.width; ++x) {
      const float zf = full.depth_mm(x, y), za = adaptive.depth_mm(x, y);
      const bool vf = std::isfinite(zf), va = std::isfinite(za);
      out.valid_full += vf;
      out.valid_adaptive += va;
      out.mask_differ += full.mask(x, y) != adaptive.mask(x, y);
      const bool centre_only = adaptive.samples(x, y) == 1;
      out.centre_only += centre_only;
      out.supersampled += !centre_only;
      if (vf != va) {
        ++out.valid_differ;
        continue;
      }
      if (!vf) continue;
      const double dz = std::abs(static_cast<double>(za) - static_cast<double>(zf));
      if (centre_only) {
        const double sd = model.noise_sd_mm(full.amplitude(x, y));
        out.interior_max_mm = std::max(out.interior_max_mm, dz);
        out.interior_max_sd = std::max(out.interior_max_sd, dz / sd);
        out.interior_sd.push_back(dz / sd);
      } else {
        out.edge_max_mm = std::max(out.edge_max_mm, dz);
      }
    }
  }
}

void print(const char* what, const Comparison& c) {
  std::printf(
      "[ %s ] valid full %d adaptive %d differ %d; centre-only %.1f %% of pixels; mask differ "
      "%d; interior |dz| max %.4f mm = %.4f SD, p99 %.4f SD; supersampled |dz| max %.2g "
      "mm\n",
      what, c.valid_full, c.valid_adaptive, c.valid_differ,
      100.0 * c.centre_only / std::max(c.centre_only + c.supersampled, 1), c.mask_differ,
      c.interior_max_mm, c.interior_max_sd, c.interior_p99_sd(), c.edge_max_mm);
}

void expect_equivalent(const Comparison& c) {
  // The sub-sampled pixels are computed as in the full render: same mixed depth.
  EXPECT_LT(c.edge_max_mm, 1e-3);
  EXPECT_EQ(c.mask_differ, 0);
  // Interior: the centre ray's distance; the sub-samples' spread on a smooth surface moves the
  // phasor mean by far less than the noise. (A mixed pixel taken for interior would be off
  // by a large part of its depth step, many SD.)
  EXPECT_LT(c.interior_max_sd, 0.05);
  EXPECT_LT(c.interior_p99_sd(), 0.01);
  // Validity hinges on the amplitude only; the tent-filtered amplitude may move a pixel lying
  // at the amplitude threshold across it.
  EXPECT_LE(c.valid_differ, std::max(2, c.valid_full / 2000));
}

/// The demo's scene and sensor: thr, azure-nfov, its whole workflow, no colour.
SceneRequest thr_request() {
  SceneRequest req;
  req.scene = "thr";
  req.frames = 560;
  req.color = false;
  return req;
}

TEST(AdaptiveSupersampling, PlateBeforeWallMatchesFullRender) {
  const ToFPreset p = preset_or_die("azure-nfov");
  Scene s;
  s.frames = 1;
  s.camera.base = Trajectory::fixed(Eigen::Isometry3d::Identity());
  SceneObject plate;
  plate.name = "plate";
  plate.parts.push_back({std::make_shared<geometry::Mesh>(box({300, 200, 2.0}, {40, 20, 601})),
                         Material{0.8, {0.8, 0.8, 0.8}, false}});
  s.objects.push_back(plate);
  SceneObject wall = flat("wall", 6000, 6000, 0.8);
  wall.pose = Trajectory::fixed(plane_pose(1300, 20 * kDeg));
  s.objects.push_back(wall);
  RenderOptions o = ideal(3);
  o.systematic_error = true;
  o.adaptive_supersampling = false;
  const ToFImage full = Renderer(s, p, o).render(0).tof;
  o.adaptive_supersampling = true;
  Renderer adaptive(s, p, o);
  const ToFImage fast = adaptive.render(0).tof;
  Comparison c;
  compare(full, fast, adaptive.model(), c);
  print("plate before a tilted wall", c);
  expect_equivalent(c);
  EXPECT_EQ(c.valid_differ, 0);
  EXPECT_GT(c.centre_only, 0.9 * p.depth.width * p.depth.height);
  // The plate's silhouette is supersampled: every pixel whose 3 x 3 sub-samples see both.
  EXPECT_GT(c.supersampled, 2 * (300 + 200) * p.depth.fx / 600);
}

TEST(AdaptiveSupersampling, ThrSceneMatchesFullRender) {
  // The demo's scene and sensor, frames in the pivot, landmark and navigation phases.
  const SceneRequest req = thr_request();
  auto scene = build_scene(req);
  ASSERT_TRUE(scene) << scene.error();
  RenderOptions o = render_options(req);
  o.random_noise = false;
  o.truth = false;
  o.adaptive_supersampling = false;
  Renderer full(*scene, *preset(req.preset), o);
  o.adaptive_supersampling = true;
  Renderer adaptive(*scene, *preset(req.preset), o);
#ifdef TOFNAV_SANITIZED
  const std::vector<int> frames = {480};
#else
  const std::vector<int> frames = {60, 250, 480};
#endif
  Comparison c;
  for (const int f : frames) {
    compare(full.render(f).tof, adaptive.render(f).tof, adaptive.model(), c);
  }
  print("thr azure-nfov 3x3", c);
  expect_equivalent(c);
  EXPECT_GT(c.centre_only, 0.5 * (c.centre_only + c.supersampled));
}

TEST(AdaptiveSupersampling, ThrTruthAsCastByBruteForce) {
  // The visible fractions (from the mask, the object alone cast only where the mask is another
  // object) equal casting both the object alone and the whole scene on every pixel.
  const SceneRequest req = thr_request();
  auto scene = build_scene(req);
  ASSERT_TRUE(scene) << scene.error();
  const ToFPreset p = *preset(req.preset);
  Renderer renderer(*scene, p, render_options(req));
  Raycaster raycaster(*scene);
#ifdef TOFNAV_SANITIZED
  const std::vector<int> frames = {480};
#else
  const std::vector<int> frames = {60, 250, 480};
#endif
  int compared = 0;
  int in_truth = 0;
  for (const SceneObject& o : scene->objects) in_truth += o.in_truth ? 1 : 0;
  for (const int f : frames) {
    const RenderedFrame rendered = renderer.render(f);
    const SceneState state = scene_state(*scene, scene->t_ms(f), req.seed);
    raycaster.set_state(state);
    for (std::size_t i = 0; i < scene->objects.size(); ++i) {
      const SceneObject& o = scene->objects[i];
      if (!o.in_truth) continue;
      const Visibility brute = measure_visibility(raycaster, p.depth, state.camera_to_world,
                                                  static_cast<int>(i), 0.0, 1, nullptr);
      EXPECT_EQ(rendered.truth.objects.at(o.name).visible_fraction, brute.fraction())
          << o.name << " frame " << f;
      ++compared;
    }
  }
  // Impactor, pointer, DRF and the anatomy at least, on every frame rendered.
  EXPECT_GE(in_truth, 4);
  EXPECT_EQ(compared, in_truth * static_cast<int>(frames.size()));
}

TEST(AdaptiveSupersampling, OffOrEvenSubSamplingCastsAll) {
  Scene s = plane_scene(800, 0);
  const ToFPreset p = preset_or_die("pmd-224");
  for (const int n : {1, 2, 4}) {
    RenderOptions o = ideal(n);
    const ToFImage img = Renderer(s, p, o).render(0).tof;
    for (const std::uint8_t k : img.samples.pixels) ASSERT_EQ(k, n * n) << n;
  }
  RenderOptions o = ideal(3);
  o.adaptive_supersampling = false;
  const ToFImage img = Renderer(s, p, o).render(0).tof;
  for (const std::uint8_t k : img.samples.pixels) ASSERT_EQ(k, 9);
}

}  // namespace
}  // namespace tofnav::sim::test
