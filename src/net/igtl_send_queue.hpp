#pragma once
// One client's outgoing messages: bounded in bytes, the oldest whole messages dropped beyond the
// bound (never the one being sent: that would cut the stream), and the age of its backlog.
// Pure: the server's I/O thread writes from front() and reports progress with consume().

#include <chrono>
#include <cstddef>
#include <deque>
#include <optional>

#include "net/igtl_messages.hpp"

namespace tofnav::net {

class IgtlSendQueue {
 public:
  using Clock = std::chrono::steady_clock;

  explicit IgtlSendQueue(std::size_t max_bytes) : max_bytes_(max_bytes) {}

  /// Queues a message; returns how many older messages were dropped to stay within the bound.
  int push(IgtlPacked message, Clock::time_point now);

  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  std::size_t bytes() const { return bytes_; }  ///< unsent bytes of the queued messages

  /// The unsent bytes of the front message (empty() must be false).
  const std::uint8_t* front_data() const;
  std::size_t front_size() const;

  /// `n` bytes of the front message were sent; returns true when that completed it.
  bool consume(std::size_t n);

  /// How long the client has been behind: since the queueing of the oldest message it has
  /// neither received nor skipped past by receiving a later one (dropped messages count).
  /// nullopt when nothing is pending.
  std::optional<Clock::duration> backlog(Clock::time_point now) const;

 private:
  struct Item {
    IgtlPacked message;
    std::size_t sent = 0;  ///< bytes already written
    Clock::time_point queued;
  };
  std::size_t max_bytes_;
  std::deque<Item> items_;
  std::size_t bytes_ = 0;
  std::optional<Clock::time_point> behind_since_;
};

}  // namespace tofnav::net
