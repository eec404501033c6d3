// PNG frames through the reader's decoders (16-bit depth/amplitude, 8-bit masks, colour).
#include "fuzz_util.hpp"
#include "sensor/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  (void)tofnav::sensor::decode_png16(bytes, "fuzz.png");
  (void)tofnav::sensor::decode_png8(bytes, "fuzz.png");
  (void)tofnav::sensor::decode_rgb(bytes, "fuzz.png");
  return 0;
}
