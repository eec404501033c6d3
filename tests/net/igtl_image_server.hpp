#pragma once
// A test OpenIGTLink image server: IMAGE messages packed by the real libopenigtlink
// (igtl::ImageMessage), sent to one client at a time over a socket listening on 127.0.0.1 only
// (the library's own ServerSocket listens on every interface). It can stop listening and start
// again on the same port: a server that restarts.

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <igtlImageMessage.h>
#include <igtlTimeStamp.h>
#include <igtl_util.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "net/igtl_messages.hpp"
#include "net/igtl_socket.hpp"

namespace tofnav::test {

using Bytes = std::vector<std::uint8_t>;

/// What an IMAGE message holds, the library's fields as they are set.
struct ImageSpec {
  std::string name = "Depth";
  double timestamp_s = 1000;
  int width = 4, height = 3, depth = 1;  ///< depth: slices
  int scalar_type = igtl::ImageMessage::TYPE_UINT16;
  int components = 1;
  bool big_endian = false;        ///< pixel data byte order (the header is always big-endian)
  std::vector<std::uint8_t> raw;  ///< pixel bytes in that order; empty = zeros
  int sub_width = 0;              ///< > 0: a sub-volume of this width at offset 0
};

inline Bytes pack_image(const ImageSpec& s) {
  igtl::ImageMessage::Pointer m = igtl::ImageMessage::New();
  m->SetDeviceName(s.name.c_str());
  igtl::TimeStamp::Pointer stamp = igtl::TimeStamp::New();
  stamp->SetTime(s.timestamp_s);
  m->SetTimeStamp(stamp);
  m->SetDimensions(s.width, s.height, s.depth);
  if (s.sub_width > 0) m->SetSubVolume(s.sub_width, s.height, s.depth, 0, 0, 0);
  m->SetSpacing(1.0f, 1.0f, 1.0f);
  m->SetScalarType(s.scalar_type);
  m->SetNumComponents(s.components);
  m->SetEndian(s.big_endian ? igtl::ImageMessage::ENDIAN_BIG : igtl::ImageMessage::ENDIAN_LITTLE);
  m->AllocateScalars();
  const std::size_t bytes = static_cast<std::size_t>(m->GetSubVolumeImageSize());
  std::memset(m->GetScalarPointer(), 0, bytes);
  if (!s.raw.empty())  // (memcpy from an empty vector's null data is undefined)
    std::memcpy(m->GetScalarPointer(), s.raw.data(), std::min(bytes, s.raw.size()));
  m->Pack();
  const auto* p = static_cast<const std::uint8_t*>(m->GetPackPointer());
  return Bytes(p, p + m->GetPackSize());
}

/// Little-endian bytes of 16-bit pixels.
inline std::vector<std::uint8_t> le_bytes(const Image16& image) {
  std::vector<std::uint8_t> out(image.pixels.size() * 2);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    out[2 * i] = static_cast<std::uint8_t>(image.pixels[i]);
    out[2 * i + 1] = static_cast<std::uint8_t>(image.pixels[i] >> 8);
  }
  return out;
}

/// A uint16 IMAGE of `image`.
inline Bytes pack_image16(const std::string& name, const Image16& image, double timestamp_s) {
  ImageSpec s;
  s.name = name;
  s.timestamp_s = timestamp_s;
  s.width = image.width;
  s.height = image.height;
  s.raw = le_bytes(image);
  return pack_image(s);
}

/// `message` with its body replaced (BODY_SIZE and CRC set anew: framing intact).
inline Bytes with_body(const Bytes& message, const Bytes& body) {
  Bytes out(58 + body.size());
  std::copy_n(message.begin(), 58, out.begin());
  std::copy(body.begin(), body.end(), out.begin() + 58);
  auto put = [&](std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out[at + i] = static_cast<std::uint8_t>(v >> (8 * (7 - i)));
  };
  put(42, body.size());
  put(50, crc64(out.data() + 58, body.size(), crc64(nullptr, 0, 0)));
  return out;
}

class ImageServer {
 public:
  /// Listens on 127.0.0.1:`port` (0 = a free one).
  explicit ImageServer(int port = 0) { listen(port); }

  int port() const { return port_; }

  /// Listens again (after stop()) on the same port.
  void listen(int port) {
    auto fd = net::igtl_listen("127.0.0.1", port, 4);
    if (!fd) throw std::runtime_error(fd.error());
    listener_ = std::move(*fd);
    port_ = net::igtl_local_endpoint(listener_.get())->port;
  }
  void restart() { listen(port_); }

  /// Waits for a client; false when none came within `timeout`.
  bool accept(std::chrono::milliseconds timeout) {
    pollfd p{listener_.get(), POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) != 1) return false;
    client_ = net::IgtlFd(::accept(listener_.get(), nullptr, nullptr));
    return client_.get() >= 0;
  }

  /// Sends every byte (blocking); false when the client is gone.
  bool send(const Bytes& bytes) {
    std::size_t at = 0;
    while (at < bytes.size()) {
      const ssize_t n = ::send(client_.get(), bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
      if (n <= 0) return false;
      at += static_cast<std::size_t>(n);
    }
    return true;
  }

  void drop_client() { client_.reset(); }
  /// Stops listening and closes the client (in that order: a client told of the close finds
  /// nobody listening, as after a server process ends).
  void stop() {
    listener_.reset();
    client_.reset();
  }

 private:
  net::IgtlFd listener_, client_;
  int port_ = 0;
};

}  // namespace tofnav::test
