#include "net/igtl_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tofnav::net {

IgtlFd& IgtlFd::operator=(IgtlFd&& other) noexcept {
  if (this != &other) {
    reset();
    fd_ = other.release();
  }
  return *this;
}

int IgtlFd::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void IgtlFd::reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool igtl_set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

Result<IgtlFd> igtl_listen(const std::string& address, int port, int backlog) {
  const std::string where = "OpenIGTLink server on " + address + ":" + std::to_string(port);
  if (port < 0 || port > 65535) return fail(where + ": port out of range 0..65535");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  const std::string dotted = address == "localhost" ? "127.0.0.1" : address;
  if (::inet_pton(AF_INET, dotted.c_str(), &addr.sin_addr) != 1) {
    return fail(where + ": listen address is neither 'localhost' nor an IPv4 dotted quad");
  }
  IgtlFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (fd.get() < 0) return fail(where + ": socket(): " + std::strerror(errno));
  const int on = 1;
  if (::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) != 0) {
    return fail(where + ": SO_REUSEADDR: " + std::strerror(errno));
  }
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    return fail(where + ": bind(): " + std::strerror(errno));
  }
  if (::listen(fd.get(), backlog) != 0) return fail(where + ": listen(): " + std::strerror(errno));
  if (!igtl_set_nonblocking(fd.get())) return fail(where + ": O_NONBLOCK: " + std::strerror(errno));
  return fd;
}

Result<IgtlEndpoint> igtl_local_endpoint(int fd) {
  sockaddr_in addr{};
  socklen_t size = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &size) != 0) {
    return fail(std::string("getsockname(): ") + std::strerror(errno));
  }
  char text[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &addr.sin_addr, text, sizeof text);
  return IgtlEndpoint{text, ntohs(addr.sin_port)};
}

}  // namespace tofnav::net
