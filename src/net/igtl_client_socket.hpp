#pragma once
// The client end of an OpenIGTLink image stream: a TCP connection to HOST:PORT (IPv4) with a
// timeout, and reads that wait at most a given time, so that a reader can stop between them.

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "net/igtl_socket.hpp"

namespace tofnav::net {

/// A connected nonblocking socket to `host` (a name or a dotted quad) and `port`, within
/// `timeout_ms`. The error names host, port and reason ("connection refused").
Result<IgtlFd> igtl_connect(const std::string& host, int port, int timeout_ms);

/// What one wait for bytes gave.
struct IgtlReceived {
  std::size_t bytes = 0;  ///< bytes now at the front of the buffer; 0 = none within the wait
  bool closed = false;    ///< the peer closed the connection (orderly)
};

/// Waits up to `timeout_ms` for bytes on `fd` and reads what is there into `buffer` (resized to
/// its capacity first). An error for a failed connection (reset, ...).
Result<IgtlReceived> igtl_receive(int fd, std::vector<std::uint8_t>& buffer, int timeout_ms);

}  // namespace tofnav::net
