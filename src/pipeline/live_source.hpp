#pragma once
// Sources for live serving (`tofnav serve`): a recording replayed at its own rate (PacedSource)
// and replayed forever (LoopingSource). PacedSource also notes when each frame was delivered,
// the start of its frame-to-message latency and its capture time on the wall clock.

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "sensor/frame_source.hpp"

namespace tofnav::pipeline {

/// When a frame was delivered, on the steady clock (latency) and as its capture time on the
/// wall clock (ms since the Unix epoch: the session's start plus its t_ms, replayed).
struct FrameArrival {
  std::chrono::steady_clock::time_point delivered;
  double capture_unix_ms = 0;
};

/// Delivers each frame of `inner` when it is due: t_ms after the first frame, divided by
/// `speed` (speed <= 0: at once, every frame as fast as the consumer takes it).
class PacedSource final : public sensor::FrameSource {
 public:
  PacedSource(sensor::FrameSource& inner, double speed);
  const sensor::SourceInfo& info() const override { return inner_.info(); }
  std::optional<Result<sensor::Frame>> next() override;
  /// The arrival of a frame delivered lately (the last 256 are kept); nullopt if unknown.
  std::optional<FrameArrival> arrival(int index) const;
  /// The delivery time of the newest frame; nullopt before the first.
  std::optional<std::chrono::steady_clock::time_point> last_delivery() const;
  /// The source's frame period, from the t_ms of its first frames (33.3 ms until known).
  double frame_period_ms() const;

 private:
  sensor::FrameSource& inner_;
  double speed_;
  std::optional<std::chrono::steady_clock::time_point> start_;
  double start_unix_ms_ = 0;
  std::optional<double> first_t_ms_, last_t_ms_;
  double period_ms_ = 1000.0 / 30.0;
  mutable std::mutex mutex_;
  std::deque<std::pair<int, FrameArrival>> arrivals_;
};

/// Replays the source that `open` gives again and again: indices go on counting and t_ms goes
/// on growing (one frame period between the end of a pass and the start of the next).
/// `passes` 0 = forever.
class LoopingSource final : public sensor::FrameSource {
 public:
  using Open = std::function<std::unique_ptr<sensor::FrameSource>()>;
  LoopingSource(Open open, int passes = 0);
  const sensor::SourceInfo& info() const override { return info_; }
  std::optional<Result<sensor::Frame>> next() override;
  int pass() const { return pass_; }

 private:
  Open open_;
  int passes_;
  std::unique_ptr<sensor::FrameSource> current_;
  sensor::SourceInfo info_;
  int pass_ = 0, next_index_ = 0, frames_in_pass_ = 0;
  double offset_ms_ = 0, last_t_ms_ = 0, period_ms_ = 1000.0 / 30.0;
  std::optional<double> first_t_ms_;
};

}  // namespace tofnav::pipeline
