#pragma once
// Incoming OpenIGTLink bytes -> complete messages, checked: header version, type name, body size
// limit, body CRC. Pure (no sockets), fed with whatever recv() returned; a libFuzzer target can
// drive it directly.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace tofnav::net {

/// One complete, CRC-checked incoming message.
struct IgtlIncomingMessage {
  int header_version = 1;  ///< 1 (protocols 1-2) or 2 (protocol 3, extended header)
  std::string type;        ///< e.g. "GET_STATUS"
  std::string device_name;
  std::uint64_t timestamp = 0;     ///< OpenIGTLink 32.32 fixed point
  std::vector<std::uint8_t> body;  ///< everything after the 58-byte header
};

class IgtlInputParser {
 public:
  /// max_body_bytes: a header announcing a larger body is an error.
  explicit IgtlInputParser(std::size_t max_body_bytes) : max_body_bytes_(max_body_bytes) {}

  /// Appends bytes; returns the messages they complete, or the first problem (the stream cannot
  /// be resynchronised after one: every later call returns the same error).
  Result<std::vector<IgtlIncomingMessage>> feed(const std::uint8_t* data, std::size_t size);

  /// Bytes of the message in progress (header or body) held so far.
  std::size_t pending_bytes() const { return header_.size() + body_.size(); }
  /// Bytes that complete the current header or body: feeding no more than this completes at
  /// most one message, so that a bad message does not take the good ones before it along.
  std::size_t bytes_to_next_part() const {
    return in_body_ ? static_cast<std::size_t>(body_size_) - body_.size()
                    : kHeaderBytes - header_.size();
  }

 private:
  Status parse_header();
  Status check_body();

  static constexpr std::size_t kHeaderBytes = 58;
  std::size_t max_body_bytes_;
  std::vector<std::uint8_t> header_;  ///< up to 58 bytes of the current header
  std::vector<std::uint8_t> body_;    ///< the current body so far
  bool in_body_ = false;
  IgtlIncomingMessage current_;
  std::uint64_t body_size_ = 0;
  std::uint64_t crc_ = 0;
  std::string error_;  ///< non-empty once the stream is broken
};

}  // namespace tofnav::net
