#pragma once
// The newest published state of the browser view, shared by the request workers: publishing
// replaces it and wakes every waiting event stream; nothing is queued (newest wins).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

namespace tofnav::net {

/// One published state: its JSON text without the closing brace (so "age_ms" can be appended at
/// sending) and its capture time.
struct StateSnapshot {
  std::uint64_t sequence = 0;  ///< 0 = nothing published yet; counts publications from 1
  std::shared_ptr<const std::string> open_json;  ///< `{"index":1,...` without the final `}`
  double capture_unix_ms = 0;                    ///< the frame's capture time, ms since the epoch
};

/// Wall-clock time, ms since the Unix epoch.
double unix_now_ms();

/// The snapshot's JSON with "age_ms" = now_unix_ms - capture_unix_ms appended.
std::string json_with_age(const StateSnapshot& snapshot, double now_unix_ms);

class StateBoard {
 public:
  /// Stores `state` as the newest; throws std::invalid_argument unless it is an object holding a
  /// numeric "capture_unix_ms". Never waits for a reader.
  void publish(const nlohmann::json& state);
  StateSnapshot latest() const;
  /// The newest snapshot once its sequence exceeds `seen`, or whatever is newest after `timeout`
  /// or close() (compare the sequence to tell).
  StateSnapshot wait_newer(std::uint64_t seen, std::chrono::milliseconds timeout) const;
  /// Wakes every waiter for good; used when the server stops.
  void close();
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  StateSnapshot latest_;
  bool closed_ = false;
};

}  // namespace tofnav::net
