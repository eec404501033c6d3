// recording.json, then every frame it lists (the frame files mostly missing: each a damaged
// frame). Frame paths cannot leave the scratch folder (the reader refuses "..").
#include "fuzz_util.hpp"
#include "sensor/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto dir = tofnav::fuzz::scratch() / "recording";
  std::filesystem::create_directories(dir);
  tofnav::fuzz::put(dir / "recording.json", tofnav::fuzz::text(data, size));
  if (auto source = tofnav::sensor::open_recording(dir)) {
    for (int i = 0; i < 8; ++i)
      if (!(*source)->next()) break;
  }
  return 0;
}
