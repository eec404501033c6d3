#include "net/igtl_messages.hpp"

#include <algorithm>
#include <stdexcept>

#include <igtlMath.h>
#include <igtlStatusMessage.h>
#include <igtlStringMessage.h>
#include <igtlTimeStamp.h>
#include <igtlTransformMessage.h>
#include <igtl_util.h>

namespace tofnav::net {
namespace {

constexpr std::uint16_t kIgtlUtf8Mibenum = 106;  // IANA character set number of UTF-8

void igtl_put_be(IgtlBytes& bytes, std::size_t offset, std::uint64_t value, int width) {
  for (int i = 0; i < width; ++i) {
    bytes[offset + static_cast<std::size_t>(i)] =
        static_cast<std::uint8_t>(value >> (8 * (width - 1 - i)));
  }
}

void igtl_stamp_message(igtl::MessageBase& message, const std::string& device_name,
                        double timestamp_s) {
  message.SetDeviceName(device_name.c_str());
  igtl::TimeStamp::Pointer stamp = igtl::TimeStamp::New();
  stamp->SetTime(std::max(0.0, timestamp_s));
  message.SetTimeStamp(stamp);
}

/// Packs `message` and returns its bytes in the requested header version.
IgtlBytes igtl_packed_bytes(igtl::MessageBase& message, int header_version) {
  if (header_version != 1 && header_version != 2) {
    throw std::invalid_argument("OpenIGTLink header version " + std::to_string(header_version) +
                                " (expected 1 or 2)");
  }
  message.Pack();
  const auto* begin = static_cast<const std::uint8_t*>(message.GetPackPointer());
  IgtlBytes v1(begin, begin + message.GetPackSize());
  return header_version == 2 ? igtl_to_header_version_2(v1) : v1;
}

}  // namespace

IgtlBytes igtl_to_header_version_2(const IgtlBytes& v1) {
  if (v1.size() < kIgtlHeaderBytes) {
    throw std::invalid_argument("igtl_to_header_version_2: " + std::to_string(v1.size()) +
                                " bytes, shorter than a header");
  }
  constexpr std::size_t kMetadataHeaderBytes = 2;  // INDEX_COUNT = 0: no metadata
  const std::size_t content = v1.size() - kIgtlHeaderBytes;
  IgtlBytes out(kIgtlHeaderBytes + kIgtlExtendedHeaderBytes + content + kMetadataHeaderBytes, 0);
  std::copy(v1.begin(), v1.begin() + kIgtlHeaderBytes, out.begin());
  const std::size_t ext = kIgtlHeaderBytes;
  igtl_put_be(out, ext + 0, kIgtlExtendedHeaderBytes, 2);  // EXT_HEADER_SIZE
  igtl_put_be(out, ext + 2, kMetadataHeaderBytes, 2);  // METADATA_HEADER_SIZE (index count only)
  igtl_put_be(out, ext + 4, 0, 4);                     // METADATA_SIZE
  igtl_put_be(out, ext + 8, 0, 4);                     // MSG_ID
  std::copy(v1.begin() + kIgtlHeaderBytes, v1.end(), out.begin() + ext + kIgtlExtendedHeaderBytes);
  const std::size_t body = out.size() - kIgtlHeaderBytes;
  igtl_put_be(out, 0, 2, 2);      // header version
  igtl_put_be(out, 42, body, 8);  // BODY_SIZE
  const std::uint64_t crc = crc64(out.data() + kIgtlHeaderBytes, body, crc64(nullptr, 0, 0));
  igtl_put_be(out, 50, crc, 8);
  return out;
}

IgtlBytes pack_igtl_transform(const IgtlTransform& transform, double timestamp_s,
                              int header_version) {
  igtl::TransformMessage::Pointer message = igtl::TransformMessage::New();
  igtl_stamp_message(*message, transform.name, timestamp_s);
  igtl::Matrix4x4 matrix;
  const Eigen::Matrix4d& m = transform.pose.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) matrix[r][c] = static_cast<float>(m(r, c));
  }
  message->SetMatrix(matrix);
  return igtl_packed_bytes(*message, header_version);
}

IgtlBytes pack_igtl_string(const std::string& device_name, const std::string& text,
                           double timestamp_s, int header_version) {
  if (text.size() > kIgtlMaxStringBytes) {
    throw std::invalid_argument("OpenIGTLink STRING '" + device_name +
                                "': " + std::to_string(text.size()) + " bytes, more than 65535");
  }
  igtl::StringMessage::Pointer message = igtl::StringMessage::New();
  igtl_stamp_message(*message, device_name, timestamp_s);
  message->SetEncoding(kIgtlUtf8Mibenum);
  message->SetString(text.c_str());
  return igtl_packed_bytes(*message, header_version);
}

IgtlBytes pack_igtl_status(const std::string& device_name, int code, const std::string& text,
                           double timestamp_s, int header_version) {
  igtl::StatusMessage::Pointer message = igtl::StatusMessage::New();
  igtl_stamp_message(*message, device_name, timestamp_s);
  message->SetCode(code);
  message->SetSubCode(0);
  message->SetErrorName("");
  message->SetStatusString(text.c_str());
  return igtl_packed_bytes(*message, header_version);
}

std::vector<IgtlPacked> pack_igtl_frame(const IgtlFrame& frame, int header_version) {
  std::vector<IgtlPacked> out;
  out.reserve(frame.transforms.size() + frame.strings.size());
  for (const IgtlTransform& transform : frame.transforms) {
    out.push_back(std::make_shared<const IgtlBytes>(
        pack_igtl_transform(transform, frame.timestamp_s, header_version)));
  }
  for (const auto& [name, text] : frame.strings) {
    out.push_back(std::make_shared<const IgtlBytes>(
        pack_igtl_string(name, text, frame.timestamp_s, header_version)));
  }
  return out;
}

}  // namespace tofnav::net
