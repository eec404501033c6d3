// What an OpenIGTLink client sends to `tofnav serve`: the server's input parser, fed the bytes in
// chunks whose sizes the input itself picks (its first byte), as a socket delivers them.
#include "fuzz_util.hpp"
#include "net/igtl_input_parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  tofnav::net::IgtlInputParser parser(1u << 16);
  for (std::size_t at = 1; at < size; at += chunk) {
    const std::size_t n = std::min(chunk, size - at);
    auto messages = parser.feed(data + at, n);
    if (!messages) break;
  }
  return 0;
}
