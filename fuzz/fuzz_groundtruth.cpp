// groundtruth.jsonl beside a fixed, valid recording.json of three frames.
#include "fuzz_util.hpp"
#include "sensor/recording.hpp"

namespace {
const char* kRecording = R"({"format": "tofnav-recording", "version": 1,
 "depth_camera": {"width": 4, "height": 3, "fx": 5, "fy": 5, "cx": 2, "cy": 1.5,
                  "distortion": [0, 0, 0, 0, 0]},
 "depth_unit_mm": 1, "mask_ids": {"1": "impactor"},
 "frames": [{"index": 0, "t_ms": 0, "depth": "d0.png"}, {"index": 1, "t_ms": 33, "depth": "d1.png"},
            {"index": 2, "t_ms": 66, "depth": "d2.png"}]})";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto dir = tofnav::fuzz::scratch() / "groundtruth";
  static const bool ready = [&] {
    std::filesystem::create_directories(dir);
    tofnav::fuzz::put(dir / "recording.json", kRecording);
    return true;
  }();
  (void)ready;
  tofnav::fuzz::put(dir / "groundtruth.jsonl", tofnav::fuzz::text(data, size));
  (void)tofnav::sensor::open_recording(dir);
  return 0;
}
