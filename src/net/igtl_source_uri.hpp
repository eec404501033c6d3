#pragma once
// The address of an OpenIGTLink image stream: igtl://HOST:PORT?depth=NAME[&amplitude=NAME],
// NAME being the device name of the IMAGE messages (PLUS Server: the channel's image name).

#include <string>
#include <string_view>

#include "core/result.hpp"

namespace tofnav::net {

struct IgtlSourceUri {
  std::string host;       ///< a name ("localhost") or an IPv4 dotted quad
  int port = 0;           ///< 1..65535
  std::string depth;      ///< device name of the depth IMAGE messages
  std::string amplitude;  ///< device name of the amplitude / IR IMAGE messages; "" = none
  std::string text;       ///< the URI as given
};

/// Whether `text` is meant as an OpenIGTLink URI (starts with "igtl://").
bool is_igtl_uri(std::string_view text);

/// The URI's parts; the error names the URI and what is wrong (missing port, unknown key, a
/// device name longer than the header's 20 bytes, ...).
Result<IgtlSourceUri> parse_igtl_uri(std::string_view text);

}  // namespace tofnav::net
