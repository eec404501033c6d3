#include "pipeline/live_source.hpp"

#include <cmath>
#include <thread>

namespace tofnav::pipeline {
namespace {

double unix_ms_now() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

PacedSource::PacedSource(sensor::FrameSource& inner, double speed) : inner_(inner), speed_(speed) {}

std::optional<Result<sensor::Frame>> PacedSource::next() {
  auto next = inner_.next();
  if (!next || !*next) return next;
  sensor::Frame& frame = next->value();
  using clock = std::chrono::steady_clock;
  if (!start_) {
    start_ = clock::now();
    start_unix_ms_ = unix_ms_now();
    first_t_ms_ = frame.t_ms;
  }
  std::optional<double> step;
  if (last_t_ms_ && frame.t_ms > *last_t_ms_) step = frame.t_ms - *last_t_ms_;
  last_t_ms_ = frame.t_ms;
  FrameArrival arrival;
  if (speed_ > 0) {
    const double due_ms = (frame.t_ms - *first_t_ms_) / speed_;
    std::this_thread::sleep_until(
        *start_ + std::chrono::microseconds(static_cast<long long>(due_ms * 1000.0)));
    arrival.capture_unix_ms = start_unix_ms_ + due_ms;
  } else {
    arrival.capture_unix_ms = unix_ms_now();  // as fast as possible: captured when read
  }
  arrival.delivered = clock::now();
  std::lock_guard lock(mutex_);
  // The period from the steps between frames; a gap in the recording does not change it.
  if (step && (*step < 4 * period_ms_ || arrivals_.size() < 3)) period_ms_ = *step;
  arrivals_.emplace_back(frame.index, arrival);
  while (arrivals_.size() > 256) arrivals_.pop_front();
  return next;
}

std::optional<FrameArrival> PacedSource::arrival(int index) const {
  std::lock_guard lock(mutex_);
  for (auto it = arrivals_.rbegin(); it != arrivals_.rend(); ++it) {
    if (it->first == index) return it->second;
  }
  return std::nullopt;
}

std::optional<std::chrono::steady_clock::time_point> PacedSource::last_delivery() const {
  std::lock_guard lock(mutex_);
  if (arrivals_.empty()) return std::nullopt;
  return arrivals_.back().second.delivered;
}

double PacedSource::frame_period_ms() const {
  std::lock_guard lock(mutex_);
  return period_ms_;
}

LoopingSource::LoopingSource(Open open, int passes)
    : open_(std::move(open)), passes_(passes), current_(open_()) {
  info_ = current_->info();
  if (passes_ != 1) info_.frame_count.reset();  // endless, or several passes
  if (passes_ > 1 && current_->info().frame_count) {
    info_.frame_count = *current_->info().frame_count * passes_;
  }
}

std::optional<Result<sensor::Frame>> LoopingSource::next() {
  for (;;) {
    auto next = current_->next();
    if (next) {
      if (!*next) return next;
      sensor::Frame& frame = next->value();
      if (!first_t_ms_) first_t_ms_ = frame.t_ms;
      if (frames_in_pass_ > 0 && frame.t_ms > last_t_ms_ - offset_ms_) {
        period_ms_ = frame.t_ms - (last_t_ms_ - offset_ms_);
      }
      ++frames_in_pass_;
      frame.index = next_index_++;
      frame.t_ms += offset_ms_;
      last_t_ms_ = frame.t_ms;
      return next;
    }
    if (frames_in_pass_ == 0) return std::nullopt;  // an empty pass: nothing to loop
    ++pass_;
    if (passes_ > 0 && pass_ >= passes_) return std::nullopt;
    offset_ms_ = last_t_ms_ + period_ms_ - *first_t_ms_;
    frames_in_pass_ = 0;
    current_ = open_();
    if (!current_) return std::nullopt;
  }
}

}  // namespace tofnav::pipeline
