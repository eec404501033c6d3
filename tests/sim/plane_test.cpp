// A plane at a known distance and tilt renders to the analytic depth (noise off) to 0.01 mm,
// and the raw depth is that depth quantised to the preset's unit.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic.hpp"

namespace tofnav::sim::test {
namespace {

struct PlaneCase {
  std::string preset;
  double distance;
  double tilt_deg;
  int supersampling;
};

class PlaneDepth : public ::testing::TestWithParam<PlaneCase> {};

TEST_P(PlaneDepth, MatchesAnalyticDepthWithNoiseOff) {
  const PlaneCase c = GetParam();
  const ToFPreset p = preset_or_die(c.preset);
  Renderer r(plane_scene(c.distance, c.tilt_deg * kDeg), p, ideal(c.supersampling));
  const RenderedFrame f = r.render(0);
  const auto& cam = p.depth;
  double max_error = 0;
  int checked = 0, in_range = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const double truth = plane_z(cam, x, y, c.distance, c.tilt_deg * kDeg);
      const float z = f.tof.depth_mm(x, y);
      if (truth < p.min_range_mm + 5 || truth > p.max_range_mm - 5) continue;
      // Expected amplitude (white plane): incidence cosine, 1/r^2, vignetting.
      const Eigen::Vector3d ray((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0);
      const Eigen::Vector3d n = plane_pose(c.distance, c.tilt_deg * kDeg).linear().col(2);
      const ToFModel model(p);
      const double amplitude =
          model.return_amplitude(1, n.dot(ray.normalized()), truth * ray.norm(), false) *
          model.vignetting(1 / ray.norm());
      if (amplitude < 1.05 * p.min_valid_amplitude) continue;  // far, grazing: may be gated
      ++in_range;
      if (!std::isfinite(z)) continue;
      max_error = std::max(max_error, std::abs(z - truth));
      ++checked;
    }
  }
  EXPECT_GT(checked, cam.width * cam.height / 3);
  EXPECT_EQ(checked, in_range) << "pixels with enough amplitude inside the range are valid";
  EXPECT_LT(max_error, 0.01) << "max |z - analytic| over " << checked << " pixels";
  std::printf("[ %s d=%.0f tilt=%.0f ss=%d ] max error %.5f mm over %d px\n", c.preset.c_str(),
              c.distance, c.tilt_deg, c.supersampling, max_error, checked);

  // Quantisation: raw value = round(z / unit), 0 where invalid.
  const DepthImage raw = r.quantize_depth(f.tof.depth_mm);
  for (std::size_t i = 0; i < raw.pixels.size(); ++i) {
    const float z = f.tof.depth_mm.pixels[i];
    if (std::isfinite(z)) {
      ASSERT_EQ(raw.pixels[i], static_cast<std::uint16_t>(std::lround(z / p.depth_unit_mm)));
    } else {
      ASSERT_EQ(raw.pixels[i], 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Presets, PlaneDepth,
    ::testing::Values(PlaneCase{"azure-nfov", 1000, 0, 1}, PlaneCase{"azure-nfov", 1000, 0, 3},
                      PlaneCase{"azure-nfov", 800, 35, 3}, PlaneCase{"azure-nfov", 1200, -50, 1},
                      PlaneCase{"kinect-v2", 900, 25, 3}, PlaneCase{"pmd-224", 600, 40, 1},
                      PlaneCase{"pmd-224", 600, 30, 3}, PlaneCase{"pmd-224", 700, 0, 4}));

// A supersampled pixel measures the phasor sum of its sub-samples' returns: on a plane, each
// sub-sample's distance, incidence and amplitude are known in closed form.
TEST(PlaneDepth, SupersampledPixelsAreThePhasorSumOfTheirSubSamples) {
  for (const std::string name : {"pmd-224", "azure-nfov"}) {
    const ToFPreset p = preset_or_die(name);
    const ToFModel model(p);
    const double d = 600, tilt = 40 * kDeg;
    const int n = 3;
    RenderOptions o = ideal(n);
    o.adaptive_supersampling = false;  // every pixel's sub-samples (adaptive: adaptive_test)
    Renderer r(plane_scene(d, tilt), p, o);
    const RenderedFrame f = r.render(0);
    const auto& cam = p.depth;
    const Eigen::Vector3d normal = plane_pose(d, tilt).linear().col(2);
    double max_error = 0, max_centre_ray = 0;
    for (int y = 0; y < cam.height; y += 3) {
      for (int x = 0; x < cam.width; x += 3) {
        PixelReturns px;
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const Eigen::Vector3d ray((x + (sx + 0.5) / n - 0.5 - cam.cx) / cam.fx,
                                      (y + (sy + 0.5) / n - 0.5 - cam.cy) / cam.fy, 1.0);
            const Eigen::Vector3d u = ray.normalized();
            const double t = normal.dot(Eigen::Vector3d(0, 0, d)) / normal.dot(u);
            model.add(px, t, model.return_amplitude(1.0, normal.dot(u), t, false));
          }
        }
        const double z = model.combine(px, n * n).radial_mm /
                         Eigen::Vector3d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1).norm();
        const float got = f.tof.depth_mm(x, y);
        if (!std::isfinite(got)) continue;
        max_error = std::max(max_error, std::abs(got - z));
        max_centre_ray = std::max(max_centre_ray, std::abs(got - plane_z(cam, x, y, d, tilt)));
      }
    }
    std::printf(
        "[ %s d=600 tilt=40 ss=3 ] |z - phasor sum| max %.5f mm; |z - centre ray| max %.5f mm\n",
        name.c_str(), max_error, max_centre_ray);
    EXPECT_LT(max_error, 0.002);
  }
}

TEST(Quantisation, RoundsToTheDepthUnit) {
  const ToFPreset p = preset_or_die("azure-nfov");
  Renderer r(plane_scene(1000, 0), p, ideal());
  ImageF z(4, 1);
  z.pixels = {999.49f, 999.51f, std::nanf(""), 70000.f};
  const DepthImage q = r.quantize_depth(z);
  EXPECT_EQ(q.pixels[0], 999);
  EXPECT_EQ(q.pixels[1], 1000);
  EXPECT_EQ(q.pixels[2], 0);
  EXPECT_EQ(q.pixels[3], 65535);
}

}  // namespace
}  // namespace tofnav::sim::test
