#pragma once
// POSIX pieces of the OpenIGTLink server: an owned descriptor and a nonblocking IPv4 listening
// socket bound to one address (never 0.0.0.0 unless asked for).

#include <string>

#include "core/result.hpp"

namespace tofnav::net {

/// Owns a file descriptor; closes it on destruction.
class IgtlFd {
 public:
  IgtlFd() = default;
  explicit IgtlFd(int fd) : fd_(fd) {}
  IgtlFd(IgtlFd&& other) noexcept : fd_(other.release()) {}
  IgtlFd& operator=(IgtlFd&& other) noexcept;
  IgtlFd(const IgtlFd&) = delete;
  IgtlFd& operator=(const IgtlFd&) = delete;
  ~IgtlFd() { reset(); }

  int get() const { return fd_; }
  int release();
  void reset();

 private:
  int fd_ = -1;
};

/// A bound IPv4 endpoint, as getsockname() reports it.
struct IgtlEndpoint {
  std::string address;  ///< dotted quad
  int port = 0;
};

/// A nonblocking listening TCP socket with SO_REUSEADDR on `address` ("localhost" or an IPv4
/// dotted quad) and `port` (0 = a free one). The error names the address, port and reason.
Result<IgtlFd> igtl_listen(const std::string& address, int port, int backlog);

/// The local endpoint of a socket.
Result<IgtlEndpoint> igtl_local_endpoint(int fd);

/// Sets O_NONBLOCK; false on failure.
bool igtl_set_nonblocking(int fd);

}  // namespace tofnav::net
