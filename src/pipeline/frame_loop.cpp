#include "pipeline/frame_loop.hpp"

#include <chrono>
#include <exception>
#include <thread>

namespace tofnav::pipeline {
namespace {

// One-slot (drop mode) or bounded hand-over between the two threads.
class Mailbox {
 public:
  explicit Mailbox(bool drop) : drop_(drop) {}

  // Returns false when the consumer has gone.
  bool put(sensor::Frame&& frame, LoopStats& stats) {
    std::unique_lock lock(mutex_);
    if (!drop_) space_.wait(lock, [&] { return !slot_ || closed_; });
    if (closed_) return false;
    if (slot_) {
      ++dropped_;
      ++stats.frames_dropped;
    }
    slot_ = std::move(frame);
    ready_.notify_one();
    return true;
  }

  // The newest frame and the drops before it; nullopt when finished and empty.
  std::optional<std::pair<sensor::Frame, int>> take() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return slot_.has_value() || finished_; });
    if (!slot_) return std::nullopt;
    std::pair<sensor::Frame, int> out{std::move(*slot_), dropped_};
    slot_.reset();
    dropped_ = 0;
    space_.notify_one();
    return out;
  }

  void finish() {
    std::lock_guard lock(mutex_);
    finished_ = true;
    ready_.notify_all();
  }
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    space_.notify_all();
  }

 private:
  bool drop_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::optional<sensor::Frame> slot_;
  int dropped_ = 0;
  bool finished_ = false, closed_ = false;
};

}  // namespace

LoopStats run_frame_loop(sensor::FrameSource& source, const FrameHandler& handle,
                         const ErrorHandler& on_error, const LoopOptions& options,
                         const std::atomic<bool>* stop) {
  LoopStats stats;
  Mailbox mailbox(options.drop_when_behind);
  const auto stopped = [&] { return stop && stop->load(); };

  std::exception_ptr handler_error;  // thrown by on_error: rethrown on the caller's thread
  std::thread acquisition([&] {
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    std::optional<double> first_t;
    int next_index = 0;  // of the frame after the last one read
    try {
      while (!stopped()) {
        std::optional<Result<sensor::Frame>> next;
        try {
          next = source.next();
        } catch (const std::exception& e) {
          stats.source_error = std::string("frame source failed: ") + e.what();
        } catch (...) {
          stats.source_error = "frame source failed (unknown exception)";
        }
        if (!stats.source_error.empty()) {
          ++stats.frames_damaged;
          if (on_error) on_error(next_index, stats.source_error);
          break;
        }
        if (!next) break;
        if (!*next) {
          ++stats.frames_damaged;
          if (on_error) on_error(next_index++, next->error());
          continue;
        }
        sensor::Frame frame = std::move(next->value());
        next_index = frame.index + 1;
        if (options.realtime) {
          if (!first_t) first_t = frame.t_ms;
          const double due_ms = (frame.t_ms - *first_t) / std::max(options.speed, 1e-6);
          std::this_thread::sleep_until(
              start + std::chrono::microseconds(static_cast<long long>(due_ms * 1000.0)));
        }
        ++stats.frames_read;
        if (!mailbox.put(std::move(frame), stats)) break;
      }
    } catch (...) {
      handler_error = std::current_exception();
    }
    mailbox.finish();
  });

  try {
    while (auto item = mailbox.take()) {
      handle(std::move(item->first), item->second);
      ++stats.frames_processed;
      if (stopped()) break;
    }
  } catch (...) {
    mailbox.close();
    // Drain so the acquisition thread can end, then rethrow.
    while (mailbox.take()) {
    }
    acquisition.join();
    throw;
  }
  mailbox.close();
  while (mailbox.take()) {
  }
  acquisition.join();
  if (handler_error) std::rethrow_exception(handler_error);
  return stats;
}

}  // namespace tofnav::pipeline
