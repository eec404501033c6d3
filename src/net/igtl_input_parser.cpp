#include "net/igtl_input_parser.hpp"

#include <algorithm>
#include <cstdio>

#include <igtl_util.h>

namespace tofnav::net {
namespace {

constexpr std::size_t kParserHeaderBytes = 58;

std::uint64_t igtl_read_be(const std::uint8_t* p, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i) v = (v << 8) | p[i];
  return v;
}

/// A NUL-padded ASCII field; false when it holds a byte outside 0x20..0x7e before its first NUL.
bool igtl_read_ascii_field(const std::uint8_t* p, std::size_t width, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < width && p[i] != 0; ++i) {
    if (p[i] < 0x20 || p[i] > 0x7e) return false;
    out.push_back(static_cast<char>(p[i]));
  }
  return true;
}

std::string igtl_hex64(std::uint64_t v) {
  char text[19];
  std::snprintf(text, sizeof text, "0x%016llx", static_cast<unsigned long long>(v));
  return text;
}

}  // namespace

Status IgtlInputParser::parse_header() {
  const std::uint8_t* h = header_.data();
  current_ = IgtlIncomingMessage{};
  const std::uint64_t version = igtl_read_be(h, 2);
  if (version != 1 && version != 2) {
    return fail("OpenIGTLink header: version " + std::to_string(version) + " (expected 1 or 2)");
  }
  current_.header_version = static_cast<int>(version);
  if (!igtl_read_ascii_field(h + 2, 12, current_.type) || current_.type.empty()) {
    return fail("OpenIGTLink header: type name is empty or not printable ASCII");
  }
  if (!igtl_read_ascii_field(h + 14, 20, current_.device_name)) {
    return fail("OpenIGTLink header (" + current_.type + "): device name is not printable ASCII");
  }
  current_.timestamp = igtl_read_be(h + 34, 8);
  body_size_ = igtl_read_be(h + 42, 8);
  crc_ = igtl_read_be(h + 50, 8);
  if (body_size_ > max_body_bytes_) {
    return fail("OpenIGTLink header (" + current_.type + "): body size " +
                std::to_string(body_size_) + " exceeds the limit of " +
                std::to_string(max_body_bytes_) + " bytes");
  }
  return ok_status();
}

Status IgtlInputParser::check_body() {
  const std::uint64_t crc = crc64(body_.data(), body_.size(), crc64(nullptr, 0, 0));
  if (crc != crc_) {
    return fail("OpenIGTLink " + current_.type + " message: CRC " + igtl_hex64(crc_) +
                " in the header, " + igtl_hex64(crc) + " computed over the " +
                std::to_string(body_.size()) + "-byte body");
  }
  return ok_status();
}

Result<std::vector<IgtlIncomingMessage>> IgtlInputParser::feed(const std::uint8_t* data,
                                                               std::size_t size) {
  if (!error_.empty()) return fail(error_);
  std::vector<IgtlIncomingMessage> done;
  std::size_t at = 0;
  while (at < size || (in_body_ && body_.size() == body_size_)) {
    if (!in_body_) {
      const std::size_t take = std::min(size - at, kParserHeaderBytes - header_.size());
      header_.insert(header_.end(), data + at, data + at + take);
      at += take;
      if (header_.size() < kParserHeaderBytes) break;
      if (Status s = parse_header(); !s) {
        error_ = s.error();
        return s.take_error();
      }
      in_body_ = true;
      body_.clear();
      body_.reserve(static_cast<std::size_t>(body_size_));
    }
    const std::size_t take =
        std::min(size - at, static_cast<std::size_t>(body_size_) - body_.size());
    body_.insert(body_.end(), data + at, data + at + take);
    at += take;
    if (body_.size() < body_size_) break;
    if (Status s = check_body(); !s) {
      error_ = s.error();
      return s.take_error();
    }
    current_.body = std::move(body_);
    done.push_back(std::move(current_));
    body_ = {};
    header_.clear();
    in_body_ = false;
  }
  return done;
}

}  // namespace tofnav::net
