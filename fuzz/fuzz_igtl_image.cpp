// What an OpenIGTLink image server sends to an igtl:// source: the framing parser, then every
// IMAGE message it completes through parse_igtl_image and the depth / amplitude conversions. The
// first byte picks the chunk size (as a socket delivers bytes) and the header version of a
// second pass that takes the rest of the input as one IMAGE body, CRC unchecked.
#include "fuzz_util.hpp"
#include "net/igtl_image.hpp"
#include "net/igtl_input_parser.hpp"

namespace {

void use(const tofnav::net::IgtlIncomingMessage& message) {
  auto image = tofnav::net::parse_igtl_image(message);
  if (!image) return;
  auto depth = tofnav::net::igtl_depth_image(*image, 0.5);
  (void)depth;
  (void)tofnav::net::igtl_amplitude_image(*image);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 64;
  tofnav::net::IgtlInputParser parser(1u << 20);
  for (std::size_t at = 1; at < size; at += chunk) {
    auto messages = parser.feed(data + at, std::min(chunk, size - at));
    if (!messages) break;
    for (const auto& m : *messages)
      if (m.type == "IMAGE") use(m);
  }
  tofnav::net::IgtlIncomingMessage direct;
  direct.type = "IMAGE";
  direct.device_name = "Depth";
  direct.header_version = (data[0] & 0x80) ? 2 : 1;
  direct.body.assign(data + 1, data + size);
  use(direct);
  return 0;
}
