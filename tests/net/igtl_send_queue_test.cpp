// IgtlSendQueue: the byte bound, which messages are dropped, and the backlog age.

#include <gtest/gtest.h>

#include <chrono>

#include "net/igtl_send_queue.hpp"

namespace tofnav::net {
namespace {

using Clock = IgtlSendQueue::Clock;
using std::chrono::milliseconds;

IgtlPacked message_of(std::size_t size, std::uint8_t fill) {
  return std::make_shared<const IgtlBytes>(size, fill);
}

TEST(IgtlSendQueue, BeyondTheBoundTheOldestMessagesAreDroppedWhole) {
  IgtlSendQueue queue(250);
  const auto t = Clock::now();
  EXPECT_EQ(queue.push(message_of(100, 1), t), 0);
  EXPECT_EQ(queue.push(message_of(100, 2), t), 0);
  EXPECT_EQ(queue.push(message_of(100, 3), t), 1);  // 300 > 250: the first goes
  EXPECT_EQ(queue.size(), 2u);
  EXPECT_EQ(queue.bytes(), 200u);
  EXPECT_EQ(queue.front_data()[0], 2);
  EXPECT_EQ(queue.push(message_of(240, 4), t), 2);  // 440: both older ones go, the new stays
  EXPECT_EQ(queue.size(), 1u);
  EXPECT_EQ(queue.front_data()[0], 4);
}

TEST(IgtlSendQueue, APartlySentFrontIsNeverDroppedSoTheStreamStaysWhole) {
  IgtlSendQueue queue(250);
  const auto t = Clock::now();
  queue.push(message_of(100, 1), t);
  EXPECT_FALSE(queue.consume(40));
  EXPECT_EQ(queue.front_size(), 60u);
  queue.push(message_of(100, 2), t);
  EXPECT_EQ(queue.push(message_of(100, 3), t), 1);  // 60 + 200 > 250: message 2 goes, not 1
  EXPECT_EQ(queue.front_data()[0], 1);
  EXPECT_EQ(queue.front_size(), 60u);
  EXPECT_TRUE(queue.consume(60));
  EXPECT_EQ(queue.front_data()[0], 3);
  EXPECT_EQ(queue.bytes(), 100u);
}

TEST(IgtlSendQueue, ASingleMessageLargerThanTheBoundIsStillQueued) {
  IgtlSendQueue queue(10);
  EXPECT_EQ(queue.push(message_of(100, 1), Clock::now()), 0);
  EXPECT_EQ(queue.size(), 1u);
}

TEST(IgtlSendQueue, BacklogRunsFromTheOldestUndeliveredMessageDroppedOnesIncluded) {
  IgtlSendQueue queue(150);
  const auto t0 = Clock::now();
  EXPECT_FALSE(queue.backlog(t0).has_value());
  queue.push(message_of(100, 1), t0);
  queue.push(message_of(100, 2), t0 + milliseconds(10));  // drops message 1
  // Message 1 was never delivered: the client is behind since t0, not since message 2.
  EXPECT_EQ(*queue.backlog(t0 + milliseconds(30)), milliseconds(30));
  queue.push(message_of(10, 3), t0 + milliseconds(20));
  EXPECT_TRUE(queue.consume(100));  // message 2 delivered: behind since message 3's queueing
  EXPECT_EQ(*queue.backlog(t0 + milliseconds(30)), milliseconds(10));
  EXPECT_TRUE(queue.consume(10));
  EXPECT_FALSE(queue.backlog(t0 + milliseconds(40)).has_value());
}

TEST(IgtlSendQueue, ConsumingMoreThanTheFrontHoldsIsABrokenInvariant) {
  IgtlSendQueue queue(1000);
  queue.push(message_of(10, 1), Clock::now());
  EXPECT_THROW(queue.consume(11), std::logic_error);
}

}  // namespace
}  // namespace tofnav::net
