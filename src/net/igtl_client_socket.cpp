#include "net/igtl_client_socket.hpp"

#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>

namespace tofnav::net {
namespace {

Result<sockaddr_in> resolve(const std::string& host, int port, const std::string& where) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || !found) return fail(where + ": cannot resolve the host: " + ::gai_strerror(rc));
  sockaddr_in addr{};
  std::memcpy(&addr, found->ai_addr, sizeof addr);
  ::freeaddrinfo(found);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  return addr;
}

}  // namespace

Result<IgtlFd> igtl_connect(const std::string& host, int port, int timeout_ms) {
  const std::string where = host + ":" + std::to_string(port);
  auto addr = resolve(host, port, where);
  if (!addr) return addr.take_error();
  IgtlFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (fd.get() < 0) return fail(where + ": socket(): " + std::strerror(errno));
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&*addr), sizeof *addr) != 0) {
    if (errno != EINPROGRESS) return fail(where + ": " + std::strerror(errno));
    pollfd p{fd.get(), POLLOUT, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready == 0) return fail(where + ": no answer within " + std::to_string(timeout_ms) + " ms");
    if (ready < 0) return fail(where + ": poll(): " + std::strerror(errno));
    int error = 0;
    socklen_t size = sizeof error;
    if (::getsockopt(fd.get(), SOL_SOCKET, SO_ERROR, &error, &size) != 0) error = errno;
    if (error != 0) return fail(where + ": " + std::strerror(error));
  }
  return fd;
}

Result<IgtlReceived> igtl_receive(int fd, std::vector<std::uint8_t>& buffer, int timeout_ms) {
  buffer.resize(buffer.capacity() > 0 ? buffer.capacity() : 1 << 16);
  pollfd p{fd, POLLIN, 0};
  const int ready = ::poll(&p, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return IgtlReceived{};
    return fail(std::string("poll(): ") + std::strerror(errno));
  }
  if (ready == 0) return IgtlReceived{};
  const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), 0);
  if (n > 0) return IgtlReceived{static_cast<std::size_t>(n), false};
  if (n == 0) return IgtlReceived{0, true};
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return IgtlReceived{};
  return fail(std::string("recv(): ") + std::strerror(errno));
}

}  // namespace tofnav::net
