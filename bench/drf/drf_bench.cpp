// DRF stages on synthetic inputs: blob detection on a 640 x 576 amplitude image, marker
// centres, correspondence of three tools among clutter, one pose-filter step.

#include <random>

#include <benchmark/benchmark.h>

#include "drf/blob_detection.hpp"
#include "drf/correspondence.hpp"
#include "drf/pose_filter.hpp"
#include "geometry/rigid.hpp"

namespace {

using namespace tofnav;

Image16 amplitude_with_discs(int count) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(1500.0, 80.0);
  std::uniform_real_distribution<double> ux(20, 620), uy(20, 556);
  Image16 img(640, 576);
  for (auto& p : img.pixels) p = static_cast<std::uint16_t>(std::clamp(noise(rng), 0.0, 65535.0));
  for (int k = 0; k < count; ++k) {
    const double cx = ux(rng), cy = uy(rng);
    for (int y = static_cast<int>(cy) - 5; y <= static_cast<int>(cy) + 5; ++y)
      for (int x = static_cast<int>(cx) - 5; x <= static_cast<int>(cx) + 5; ++x)
        if (std::hypot(x - cx, y - cy) <= 3.5) img(x, y) = 65535;
  }
  return img;
}

void BM_DetectBlobs(benchmark::State& state) {
  const Image16 img = amplitude_with_discs(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto d = drf::detect_blobs(img);
    benchmark::DoNotOptimize(&d);
  }
}
BENCHMARK(BM_DetectBlobs)->Arg(4)->Arg(16);

std::vector<drf::MarkerGeometry> tools() {
  drf::MarkerGeometry a{
      "pelvic-drf",
      "",
      11.5,
      {{-6.0, -31.75, 0.0}, {-44.0, 14.25, 0.0}, {21.0, 35.25, 0.0}, {29.0, -17.75, 0.0}},
      {},
      {},
      {}};
  drf::MarkerGeometry b{
      "femoral-drf",
      "",
      11.5,
      {{-12.25, -23.5, 0.0}, {28.75, -9.5, 0.0}, {31.75, 42.5, 0.0}, {-48.25, -9.5, 0.0}},
      {},
      {},
      {}};
  drf::MarkerGeometry c{
      "pointer",
      "",
      11.5,
      {{-7.5, -55.25, 0.0}, {-40.5, 42.75, 0.0}, {24.5, 28.75, 0.0}, {23.5, -16.25, 0.0}},
      {},
      {},
      {}};
  return {a, b, c};
}

void BM_MatchThreeTools(benchmark::State& state) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 0.3);
  std::uniform_real_distribution<double> u(-150, 150);
  const auto t = tools();
  std::vector<drf::MeasuredMarker> m;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const Eigen::Isometry3d pose =
        geometry::make_rigid(Eigen::Matrix3d::Identity(), {-150.0 + 150.0 * k, 0, 700});
    for (const auto& x : t[k].markers)
      m.push_back(
          {pose * x + Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.09 * Eigen::Matrix3d::Identity()});
  }
  for (int k = 0; k < state.range(0); ++k)
    m.push_back(
        {Eigen::Vector3d(u(rng), u(rng), 700 + 0.2 * u(rng)), 0.09 * Eigen::Matrix3d::Identity()});
  for (auto _ : state) {
    auto r = drf::match_tools(t, m);
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_MatchThreeTools)->Arg(0)->Arg(8);

void BM_PoseFilterUpdate(benchmark::State& state) {
  drf::PoseFilter f;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, 0, 700);
  const drf::Matrix6d cov = 0.01 * drf::Matrix6d::Identity();
  double t = 0;
  for (auto _ : state) {
    t += 33.0;
    auto e = f.update(t, pose, cov);
    benchmark::DoNotOptimize(&e);
  }
}
BENCHMARK(BM_PoseFilterUpdate);

}  // namespace

BENCHMARK_MAIN();
