#include "pipeline/frame_loop.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace tofnav::pipeline {
namespace {

// Frames 0..n-1 at 33 ms; every `damaged_every`-th frame is reported damaged.
class CountingSource : public sensor::FrameSource {
 public:
  CountingSource(int n, int damaged_every = 0, int sleep_us = 0)
      : n_(n), damaged_every_(damaged_every), sleep_us_(sleep_us) {}
  const sensor::SourceInfo& info() const override { return info_; }
  std::optional<Result<sensor::Frame>> next() override {
    if (i_ >= n_) return std::nullopt;
    const int i = i_++;
    if (sleep_us_) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us_));
    if (damaged_every_ && i % damaged_every_ == damaged_every_ - 1)
      return Result<sensor::Frame>(fail("frame " + std::to_string(i) + ": damaged"));
    sensor::Frame f;
    f.index = i;
    f.t_ms = 33.0 * i;
    return Result<sensor::Frame>(std::move(f));
  }

 private:
  sensor::SourceInfo info_;
  int n_, damaged_every_, sleep_us_, i_ = 0;
};

// A source whose next() throws at frame `throw_at` (a reader bug, bad_alloc, a device error):
// issue 21 found this aborting navigate through std::terminate on the acquisition thread.
class ThrowingSource : public CountingSource {
 public:
  ThrowingSource(int n, int throw_at) : CountingSource(n), throw_at_(throw_at) {}
  std::optional<Result<sensor::Frame>> next() override {
    if (calls_++ == throw_at_) throw std::runtime_error("disk on fire");
    return CountingSource::next();
  }

 private:
  int throw_at_, calls_ = 0;
};

TEST(FrameLoop, ASourceThatThrowsIsReportedAndStopsTheLoopCleanly) {
  ThrowingSource source(50, 10);
  std::vector<int> seen;
  std::vector<std::string> errors;
  const LoopStats stats = run_frame_loop(
      source, [&](sensor::Frame&& f, int) { seen.push_back(f.index); },
      [&](int, const std::string& e) { errors.push_back(e); }, LoopOptions{});
  ASSERT_EQ(seen.size(), 10u);  // the frames before it, all processed
  EXPECT_EQ(seen.back(), 9);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("disk on fire"), std::string::npos) << errors[0];
  EXPECT_EQ(stats.frames_damaged, 1);
  EXPECT_NE(stats.source_error.find("disk on fire"), std::string::npos) << stats.source_error;
}

TEST(FrameLoop, AnErrorHandlerThatThrowsStopsTheLoopAndTheErrorReachesTheCaller) {
  CountingSource source(50, 5);  // frame 4 is damaged
  int processed = 0;
  EXPECT_THROW(run_frame_loop(
                   source, [&](sensor::Frame&&, int) { ++processed; },
                   [&](int, const std::string&) { throw std::runtime_error("journal full"); },
                   LoopOptions{}),
               std::runtime_error);
  EXPECT_LE(processed, 4);
}

TEST(FrameLoop, WithoutDroppingEveryGoodFrameIsProcessedInOrder) {
  CountingSource source(200, 7);
  std::vector<int> seen, errors_at;
  std::vector<std::string> errors;
  const LoopStats stats = run_frame_loop(
      source,
      [&](sensor::Frame&& f, int dropped) {
        EXPECT_EQ(dropped, 0);
        seen.push_back(f.index);
      },
      [&](int index, const std::string& e) {
        errors.push_back(e);
        // Each damaged frame under its own index (issue 21: they were the next frame's).
        EXPECT_EQ(e, "frame " + std::to_string(index) + ": damaged");
      },
      LoopOptions{});
  EXPECT_EQ(stats.frames_damaged, 200 / 7);
  EXPECT_EQ(int(errors.size()), 200 / 7);
  EXPECT_EQ(stats.frames_processed, 200 - 200 / 7);
  EXPECT_EQ(stats.frames_dropped, 0);
  for (std::size_t k = 1; k < seen.size(); ++k) EXPECT_LT(seen[k - 1], seen[k]);
  for (int i : seen) EXPECT_NE(i % 7, 6);
}

TEST(FrameLoop, SlowProcessingDropsOldFramesAndCountsThem) {
  CountingSource source(100, 0, 500);  // a frame every 0.5 ms
  int processed = 0, dropped_sum = 0, last = -1;
  LoopOptions options;
  options.drop_when_behind = true;
  const LoopStats stats = run_frame_loop(
      source,
      [&](sensor::Frame&& f, int dropped) {
        // Each frame taken is newer than the last by exactly the frames dropped in between.
        EXPECT_EQ(f.index, last + 1 + dropped);
        last = f.index;
        dropped_sum += dropped;
        ++processed;
        std::this_thread::sleep_for(std::chrono::milliseconds(3));
      },
      nullptr, options);
  EXPECT_GT(stats.frames_dropped, 30);
  EXPECT_EQ(stats.frames_dropped, dropped_sum + (99 - last));
  EXPECT_EQ(stats.frames_processed + stats.frames_dropped, 100);
  EXPECT_EQ(processed, stats.frames_processed);
}

TEST(FrameLoop, StopFlagEndsTheLoopAndHandlerErrorsPropagate) {
  CountingSource source(100000);
  std::atomic<bool> stop{false};
  int n = 0;
  const LoopStats stats = run_frame_loop(
      source, [&](sensor::Frame&&, int) { stop = ++n >= 10; }, nullptr, LoopOptions{}, &stop);
  EXPECT_EQ(stats.frames_processed, 10);

  CountingSource again(1000);
  EXPECT_THROW(run_frame_loop(
                   again,
                   [&](sensor::Frame&& f, int) {
                     if (f.index == 5) throw std::runtime_error("boom");
                   },
                   nullptr, LoopOptions{}),
               std::runtime_error);
}

}  // namespace
}  // namespace tofnav::pipeline
