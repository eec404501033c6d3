#include "core/stats.hpp"

namespace tofnav {
namespace {

/// SplitMix64 (Steele, Lea and Flood 2014): a small fixed-sequence generator.
std::uint64_t next_random(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

void ErrorAccumulator::add(double x) {
  ++count_;
  sum_ += x;
  sq_ += x * x;
  max_ = count_ == 1 ? x : std::max(max_, x);
  const double delta = x - mean_;
  mean_ += delta / double(count_);
  m2_ += delta * (x - mean_);
  if (kept_.size() < cap_) {
    kept_.push_back(x);
    return;
  }
  // Algorithm R: the n-th value replaces a kept one with probability cap / n.
  const std::uint64_t slot = next_random(rng_) % std::uint64_t(count_);
  if (slot < cap_) kept_[std::size_t(slot)] = x;
}

ErrorStats ErrorAccumulator::stats() const {
  if (std::size_t(count_) <= cap_) return summarize(kept_);
  ErrorStats s;
  s.count = static_cast<int>(std::min<long long>(count_, 2147483647));
  s.mean = sum_ / double(count_);
  s.rms = std::sqrt(sq_ / double(count_));
  s.sd = std::sqrt(m2_ / double(count_ - 1));
  s.max = max_;
  s.p95 = quantile(0.95);
  return s;
}

}  // namespace tofnav
