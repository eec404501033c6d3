#include "net/igtl_source_uri.hpp"

#include <charconv>

namespace tofnav::net {
namespace {

constexpr std::string_view kScheme = "igtl://";
constexpr std::size_t kDeviceNameBytes = 20;  // the OpenIGTLink header's DEVICE_NAME field

bool printable(std::string_view s) {
  for (char c : s)
    if (c < 0x21 || c > 0x7e) return false;
  return true;
}

/// One `key=value` of the query into `out`; "" when it is fine, else the problem.
std::string take_pair(std::string_view pair, IgtlSourceUri& out) {
  const std::size_t eq = pair.find('=');
  if (eq == std::string_view::npos) return "'" + std::string(pair) + "' is not key=value";
  const std::string_view key = pair.substr(0, eq), value = pair.substr(eq + 1);
  std::string* field = key == "depth" ? &out.depth : key == "amplitude" ? &out.amplitude : nullptr;
  if (!field) return "unknown key '" + std::string(key) + "' (the keys are depth and amplitude)";
  if (!field->empty()) return std::string(key) + " given twice";
  if (value.empty()) return std::string(key) + " has no device name";
  if (value.size() > kDeviceNameBytes)
    return std::string(key) + " '" + std::string(value) +
           "' is longer than the 20 bytes of an OpenIGTLink device name";
  if (!printable(value)) return std::string(key) + " holds a character outside printable ASCII";
  *field = std::string(value);
  return {};
}

std::string take_authority(std::string_view authority, IgtlSourceUri& out) {
  const std::size_t colon = authority.rfind(':');
  if (colon == std::string_view::npos) return "no port (igtl://HOST:PORT?depth=NAME)";
  const std::string_view host = authority.substr(0, colon), port = authority.substr(colon + 1);
  if (host.empty()) return "no host";
  if (!printable(host) || host.find_first_of("/@[]") != std::string_view::npos)
    return "host '" + std::string(host) + "' is not a host name or IPv4 address";
  int p = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || p < 1 || p > 65535)
    return "port '" + std::string(port) + "' is not a number in 1..65535";
  out.host = std::string(host);
  out.port = p;
  return {};
}

}  // namespace

bool is_igtl_uri(std::string_view text) {
  return text.substr(0, kScheme.size()) == kScheme;
}

Result<IgtlSourceUri> parse_igtl_uri(std::string_view text) {
  const std::string who = "OpenIGTLink URI '" + std::string(text) + "': ";
  if (!is_igtl_uri(text)) return fail(who + "does not start with igtl://");
  IgtlSourceUri out;
  out.text = std::string(text);
  const std::string_view rest = text.substr(kScheme.size());
  const std::size_t q = rest.find('?');
  if (q == std::string_view::npos)
    return fail(who + "no ?depth=NAME (the device name of the depth IMAGE messages)");
  if (std::string why = take_authority(rest.substr(0, q), out); !why.empty())
    return fail(who + why);
  std::string_view query = rest.substr(q + 1);
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    if (std::string why = take_pair(query.substr(0, amp), out); !why.empty())
      return fail(who + why);
    if (amp == std::string_view::npos) break;
    query = query.substr(amp + 1);
    if (query.empty()) return fail(who + "ends with '&'");
  }
  if (out.depth.empty()) return fail(who + "no depth=NAME");
  if (out.depth == out.amplitude) return fail(who + "depth and amplitude name the same device");
  return out;
}

}  // namespace tofnav::net
