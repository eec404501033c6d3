#include "net/igtl_send_queue.hpp"

#include <stdexcept>

namespace tofnav::net {

int IgtlSendQueue::push(IgtlPacked message, Clock::time_point now) {
  if (!message) throw std::invalid_argument("IgtlSendQueue::push: null message");
  bytes_ += message->size();
  items_.push_back(Item{std::move(message), 0, now});
  if (!behind_since_) behind_since_ = now;
  int dropped = 0;
  // Drop from the oldest, sparing a partly sent front and the message just queued.
  while (bytes_ > max_bytes_ && items_.size() > 1) {
    auto victim = items_.begin();
    if (victim->sent > 0) ++victim;
    if (victim == items_.end() - 1) break;
    bytes_ -= victim->message->size() - victim->sent;
    items_.erase(victim);
    ++dropped;
  }
  return dropped;
}

const std::uint8_t* IgtlSendQueue::front_data() const {
  const Item& item = items_.front();
  return item.message->data() + item.sent;
}

std::size_t IgtlSendQueue::front_size() const {
  const Item& item = items_.front();
  return item.message->size() - item.sent;
}

bool IgtlSendQueue::consume(std::size_t n) {
  Item& item = items_.front();
  if (n > item.message->size() - item.sent) {
    throw std::logic_error("IgtlSendQueue::consume: more bytes than the front message holds");
  }
  item.sent += n;
  bytes_ -= n;
  if (item.sent < item.message->size()) return false;
  items_.pop_front();
  behind_since_.reset();
  if (!items_.empty()) behind_since_ = items_.front().queued;
  return true;
}

std::optional<IgtlSendQueue::Clock::duration> IgtlSendQueue::backlog(Clock::time_point now) const {
  if (!behind_since_) return std::nullopt;
  return now - *behind_since_;
}

}  // namespace tofnav::net
