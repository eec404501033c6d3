#include "sensor/file_util.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace tofnav::sensor {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::string reason() {
  return std::strerror(errno);
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

/// Opens `path` for reading without blocking (a FIFO opens at once) and checks, on the opened
/// file, that it is a regular file; its size in `size`.
Status open_regular(const std::filesystem::path& path, Fd& file, std::size_t& size) {
  file.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (file.fd < 0) {
    if (errno == ENOENT) return fail(path.string() + ": missing file");
    return fail(path.string() + ": cannot open (" + reason() + ")");
  }
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) return fail(path.string() + ": cannot read (" + reason() + ")");
  if (S_ISDIR(st.st_mode)) return fail(path.string() + ": is a folder, not a file");
  if (!S_ISREG(st.st_mode))
    return fail(path.string() + ": not a regular file (a device, FIFO or socket)");
  size = static_cast<std::size_t>(st.st_size);
  return ok_status();
}

/// Reads up to `max_bytes` from the opened file.
Result<std::vector<std::uint8_t>> read_up_to(const std::filesystem::path& path, const Fd& file,
                                             std::size_t size_hint, std::size_t max_bytes) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(std::min(size_hint, max_bytes));
  std::uint8_t chunk[65536];
  while (bytes.size() < max_bytes) {
    const std::size_t want = std::min(sizeof chunk, max_bytes - bytes.size());
    const ssize_t got = ::read(file.fd, chunk, want);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return fail(path.string() + ": read error (" + reason() + ")");
    if (got == 0) break;
    bytes.insert(bytes.end(), chunk, chunk + got);
  }
  return bytes;
}

}  // namespace

Result<std::vector<std::uint8_t>> read_file(const std::filesystem::path& path,
                                            std::size_t max_bytes) {
  Fd file;
  std::size_t size = 0;
  if (Status s = open_regular(path, file, size); !s) return s.take_error();
  return read_up_to(path, file, size, max_bytes);
}

Result<std::vector<std::uint8_t>> read_whole_file(const std::filesystem::path& path,
                                                  std::size_t limit_bytes,
                                                  const std::string& what) {
  Fd file;
  std::size_t size = 0;
  if (Status s = open_regular(path, file, size); !s) return s.take_error();
  const auto too_big = [&](std::size_t n) {
    return fail(path.string() + ": " + std::to_string(n) + " bytes, larger than " + what +
                " can be (" + std::to_string(limit_bytes) + " bytes)");
  };
  if (size > limit_bytes) return too_big(size);
  auto bytes = read_up_to(path, file, size, limit_bytes + 1);  // +1: a file that grew
  if (bytes && bytes->size() > limit_bytes) return too_big(bytes->size());
  return bytes;
}

Result<std::string> read_text_file(const std::filesystem::path& path, std::size_t limit_bytes) {
  auto bytes = read_whole_file(path, limit_bytes, "a text file here");
  if (!bytes) return bytes.take_error();
  return std::string(bytes->begin(), bytes->end());
}

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes, std::uint64_t hash) {
  for (std::uint8_t b : bytes) hash = (hash ^ b) * 0x100000001b3ull;
  return hash;
}

std::string hex64(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

Status write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) return fail(path.string() + ": cannot create (" + reason() + ")");
  if (std::fwrite(bytes.data(), 1, bytes.size(), f.get()) != bytes.size())
    return fail(path.string() + ": write error (" + reason() + ")");
  if (std::fclose(f.release()) != 0)
    return fail(path.string() + ": write error (" + reason() + ")");
  return ok_status();
}

Status write_file_atomic(const std::filesystem::path& path, std::string_view text) {
  auto tmp = path;
  tmp += ".tmp";
  const auto* data = reinterpret_cast<const std::uint8_t*>(text.data());
  if (auto s = write_file(tmp, {data, text.size()}); !s) return s;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return fail(path.string() + ": cannot replace (" + ec.message() + ")");
  return ok_status();
}

}  // namespace tofnav::sensor
