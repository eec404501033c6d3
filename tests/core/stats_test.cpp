// ErrorAccumulator against summarize(): the same figures to the last bit while the stream fits
// its kept sample, within the sampling error of its reservoir beyond it, in bounded memory.
#include "core/stats.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

namespace tofnav {
namespace {

std::vector<double> errors(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::gamma_distribution<double> d(2.0, 0.7);  // skewed, like absolute errors
  std::vector<double> v(n);
  for (double& x : v) x = d(rng);
  return v;
}

TEST(ErrorAccumulator, WithinTheCapItEqualsSummarizeExactly) {
  for (const std::size_t n : {0u, 1u, 2u, 7u, 1000u, 16384u}) {
    const std::vector<double> v = errors(n, 3 + std::uint32_t(n));
    ErrorAccumulator acc;
    for (double x : v) acc.add(x);
    const ErrorStats a = acc.stats(), b = summarize(v);
    EXPECT_EQ(a.count, b.count) << n;
    EXPECT_EQ(a.mean, b.mean) << n;
    EXPECT_EQ(a.sd, b.sd) << n;
    EXPECT_EQ(a.rms, b.rms) << n;
    EXPECT_EQ(a.p95, b.p95) << n;
    EXPECT_EQ(a.max, b.max) << n;
    EXPECT_EQ(acc.quantile(0.5), quantile(v, 0.5)) << n;
    EXPECT_EQ(acc.held(), n);
  }
}

TEST(ErrorAccumulator, AMillionUniformValuesGiveP95WithinTheReservoirErrorInBoundedMemory) {
  // Uniform [0, 1]: p95 = 0.95, median 0.5, mean 0.5, SD 1 / sqrt(12), RMS 1 / sqrt(3). The
  // reservoir's p95 has a standard error of sqrt(0.95 x 0.05 / 16384) = 0.0017: 0.01 is 6 of them.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ErrorAccumulator acc;
  std::vector<double> all;
  all.reserve(1000000);
  for (int k = 0; k < 1000000; ++k) {
    all.push_back(u(rng));
    acc.add(all.back());
  }
  EXPECT_EQ(acc.held(), ErrorAccumulator::kDefaultCap);
  const ErrorStats a = acc.stats(), exact = summarize(all);
  EXPECT_EQ(a.count, 1000000);
  EXPECT_NEAR(a.p95, 0.95, 0.01);
  std::printf("p95 %.4f, median %.4f from %zu kept of 10^6\n", a.p95, acc.quantile(0.5),
              acc.held());
  EXPECT_NEAR(acc.quantile(0.5), 0.5, 0.01);
  // The moments are exact, not sampled: equal to the two-pass figures up to rounding.
  EXPECT_NEAR(a.mean, exact.mean, 1e-12);
  EXPECT_NEAR(a.sd, exact.sd, 1e-12);
  EXPECT_NEAR(a.rms, exact.rms, 1e-12);
  EXPECT_EQ(a.max, exact.max);
  EXPECT_NEAR(a.sd, 1.0 / std::sqrt(12.0), 0.002);
}

TEST(ErrorAccumulator, TheSameStreamGivesTheSameFiguresBeyondTheCap) {
  const std::vector<double> v = errors(50000, 9);
  ErrorAccumulator a(1000), b(1000);
  for (double x : v) a.add(x), b.add(x);
  EXPECT_EQ(a.held(), 1000u);
  EXPECT_EQ(a.stats().p95, b.stats().p95);
  EXPECT_NEAR(a.stats().p95, summarize(v).p95, 0.1 * summarize(v).p95);
}

}  // namespace
}  // namespace tofnav
