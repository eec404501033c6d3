#pragma once
// Serialised OpenIGTLink messages, packed by libopenigtlink (1.11). Header version 1 is what the
// library writes (protocol versions 1 and 2); header version 2 (protocol 3) is the library's body
// behind a 12-byte extended header and an empty metadata section, CRC and body size recomputed.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "net/igtl_frame.hpp"

namespace tofnav::net {

using IgtlBytes = std::vector<std::uint8_t>;
using IgtlPacked =
    std::shared_ptr<const IgtlBytes>;  ///< one message, shared by every client's queue

inline constexpr std::size_t kIgtlHeaderBytes = 58;          ///< the OpenIGTLink header
inline constexpr std::size_t kIgtlExtendedHeaderBytes = 12;  ///< version-2 extended header
inline constexpr std::size_t kIgtlMaxStringBytes = 65535;    ///< STRING's length field is 16 bits

/// A TRANSFORM message (4x4 float matrix, translation in mm). header_version: 1 or 2.
IgtlBytes pack_igtl_transform(const IgtlTransform& transform, double timestamp_s,
                              int header_version);
/// A STRING message, encoding UTF-8 (MIBenum 106). Throws std::invalid_argument beyond 65535 bytes.
IgtlBytes pack_igtl_string(const std::string& device_name, const std::string& text,
                           double timestamp_s, int header_version);
/// A STATUS message: code as igtl::StatusMessage (STATUS_OK = 1), the text as its status string.
IgtlBytes pack_igtl_status(const std::string& device_name, int code, const std::string& text,
                           double timestamp_s, int header_version);
/// Every message of the frame (transforms first, then strings), all with the frame's timestamp.
std::vector<IgtlPacked> pack_igtl_frame(const IgtlFrame& frame, int header_version);

/// The header version 1 message `v1` rewritten as header version 2 (same type, name, timestamp).
IgtlBytes igtl_to_header_version_2(const IgtlBytes& v1);

}  // namespace tofnav::net
