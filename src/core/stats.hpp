#pragma once
// Summary statistics of an error sample, the ISO 5725 way (DESIGN.md): mean (trueness), SD
// (precision, n - 1), RMS, the 95th percentile (linear interpolation between order
// statistics) and the maximum. All zero for an empty sample. ErrorAccumulator gives the same
// from a stream in bounded memory.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace tofnav {

struct ErrorStats {
  int count = 0;
  double mean = 0.0, sd = 0.0, rms = 0.0, p95 = 0.0, max = 0.0;
};

/// Linear-interpolation quantile (q in [0, 1]) of a sample; 0 for an empty one.
inline double quantile(std::span<const double> values, double q) {
  if (values.empty()) return 0.0;
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * double(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

inline ErrorStats summarize(std::span<const double> values) {
  ErrorStats s;
  if (values.empty()) return s;
  s.count = static_cast<int>(values.size());
  double sum = 0.0, sq = 0.0, mx = values.front();
  for (double x : values) sum += x, sq += x * x, mx = std::max(mx, x);
  s.mean = sum / s.count;
  s.rms = std::sqrt(sq / s.count);
  double var = 0.0;
  for (double x : values) var += (x - s.mean) * (x - s.mean);
  s.sd = s.count > 1 ? std::sqrt(var / (s.count - 1)) : 0.0;
  s.max = mx;
  s.p95 = quantile(values, 0.95);
  return s;
}

/// The summary of a stream of errors in bounded memory. count, mean, RMS, SD (Welford) and max
/// are exact for any count; the kept sample is the whole stream up to `cap` values (then
/// stats() is summarize() of it, to the last bit), beyond it a uniform reservoir sample of
/// `cap` values (Vitter's algorithm R, fixed seed: the same stream gives the same figures), from
/// which the quantiles come (p95's standard error sqrt(0.95 x 0.05 / cap) / density).
class ErrorAccumulator {
 public:
  static constexpr std::size_t kDefaultCap = 16384;
  explicit ErrorAccumulator(std::size_t cap = kDefaultCap) : cap_(cap < 1 ? 1 : cap) {}

  void add(double x);
  ErrorStats stats() const;
  /// Linear-interpolation quantile of the kept sample (exact while count() <= cap).
  double quantile(double q) const { return tofnav::quantile(kept_, q); }
  long long count() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// Values held (at most the cap).
  std::size_t held() const { return kept_.size(); }

 private:
  std::size_t cap_;
  std::vector<double> kept_;
  long long count_ = 0;
  double sum_ = 0.0, sq_ = 0.0, max_ = 0.0;
  double mean_ = 0.0, m2_ = 0.0;  ///< Welford's running mean and sum of squared deviations
  std::uint64_t rng_ = 0x9E3779B97F4A7C15ull;
};

}  // namespace tofnav
