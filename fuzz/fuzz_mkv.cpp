// Azure Kinect / Femto .mkv recordings: the header (tracks, tags, calibration attachment) and
// every block, read from memory as open_source() reads a file.
#include "fuzz_util.hpp"
#include "sensor/mkv_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto source =
      tofnav::sensor::open_mkv_bytes(std::string(tofnav::fuzz::text(data, size)), "fuzz.mkv");
  if (!source) return 0;
  for (int n = 0; n < 64; ++n)
    if (!(*source)->next()) break;
  return 0;
}
