// The pieces of live serving: the watchdog's freshness, the paced replay's capture times, the
// looping replay's indices and times.
#include <chrono>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "pipeline/live_source.hpp"
#include "pipeline/watchdog.hpp"

namespace tofnav::pipeline {
namespace {

/// `n` frames 1 x 1 px, `period_ms` apart, starting at `t0_ms`.
class FakeSource final : public sensor::FrameSource {
 public:
  FakeSource(int n, double period_ms, double t0_ms = 0) : n_(n), period_(period_ms), t0_(t0_ms) {
    info_.rig.depth.width = info_.rig.depth.height = 1;
    info_.frame_count = n;
  }
  const sensor::SourceInfo& info() const override { return info_; }
  std::optional<Result<sensor::Frame>> next() override {
    if (i_ >= n_) return std::nullopt;
    sensor::Frame f;
    f.index = i_;
    f.t_ms = t0_ + period_ * i_;
    f.depth = DepthImage(1, 1, static_cast<std::uint16_t>(100 + i_));
    ++i_;
    return Result<sensor::Frame>(std::move(f));
  }

 private:
  int n_, i_ = 0;
  double period_, t0_;
  sensor::SourceInfo info_;
};

TEST(Watchdog, ValuesTurnStaleAfterThreePeriodsButNotBefore150MsThenLostAt500) {
  EXPECT_EQ(freshness(0, 33.3), Freshness::current);
  EXPECT_EQ(freshness(149, 33.3), Freshness::current);  // 3 periods = 100 ms < 150
  EXPECT_EQ(freshness(150, 33.3), Freshness::stale);
  EXPECT_EQ(freshness(499, 33.3), Freshness::stale);
  EXPECT_EQ(freshness(500, 33.3), Freshness::lost);
  // A 10 fps source: 3 periods = 300 ms.
  EXPECT_EQ(freshness(299, 100), Freshness::current);
  EXPECT_EQ(freshness(300, 100), Freshness::stale);
  // A source slower than the lost limit is lost before it is stale.
  EXPECT_EQ(freshness(510, 200), Freshness::lost);
  EXPECT_EQ(freshness(std::numeric_limits<double>::quiet_NaN(), 33.3), Freshness::lost);
}

TEST(PacedSource, CaptureTimesFollowTheRecordingDividedBySpeedAndNoFrameComesEarly) {
  FakeSource inner(5, 40.0, 1000.0);
  const double speed = 4.0;  // 10 ms between frames
  PacedSource paced(inner, speed);
  const auto start = std::chrono::steady_clock::now();
  std::vector<FrameArrival> arrivals;
  while (auto f = paced.next()) {
    ASSERT_TRUE(*f);
    const auto a = paced.arrival(f->value().index);
    ASSERT_TRUE(a.has_value());
    arrivals.push_back(*a);
  }
  ASSERT_EQ(arrivals.size(), 5u);
  for (std::size_t i = 1; i < arrivals.size(); ++i) {
    EXPECT_NEAR(arrivals[i].capture_unix_ms - arrivals[0].capture_unix_ms,
                10.0 * static_cast<double>(i), 1e-6);
    // Never before it is due (sleep_until), whatever the machine's load.
    const double delivered_ms =
        std::chrono::duration<double, std::milli>(arrivals[i].delivered - start).count();
    EXPECT_GE(delivered_ms, 10.0 * static_cast<double>(i) - 0.01);
  }
  EXPECT_NEAR(paced.frame_period_ms(), 40.0, 1e-9);
  EXPECT_FALSE(paced.arrival(99).has_value());
}

TEST(LoopingSource, IndicesAndTimesGoOnAcrossPasses) {
  int opened = 0;
  LoopingSource loop(
      [&opened] {
        ++opened;
        return std::make_unique<FakeSource>(3, 33.0, 500.0);
      },
      3);
  std::vector<sensor::Frame> frames;
  while (auto f = loop.next()) {
    ASSERT_TRUE(*f);
    frames.push_back(std::move(f->value()));
  }
  ASSERT_EQ(frames.size(), 9u);
  EXPECT_EQ(opened, 3);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].index, static_cast<int>(i));
    EXPECT_NEAR(frames[i].t_ms, 500.0 + 33.0 * static_cast<double>(i),
                1e-9);  // one period between passes
    EXPECT_EQ(frames[i].depth.pixels[0], 100 + static_cast<int>(i % 3));
  }
  EXPECT_EQ(loop.info().frame_count.value_or(0), 9);
}

TEST(LoopingSource, AnEmptyRecordingEndsInsteadOfSpinning) {
  LoopingSource loop([] { return std::make_unique<FakeSource>(0, 33.0); });
  EXPECT_FALSE(loop.next().has_value());
}

}  // namespace
}  // namespace tofnav::pipeline
