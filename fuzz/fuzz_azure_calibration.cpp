// Azure Kinect calibration JSON (and the plain folder's intrinsics.json); a parsed depth camera
// is fitted for its own sensor size.
#include "fuzz_util.hpp"
#include "sensor/azure_kinect.hpp"
#include "sensor/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = tofnav::fuzz::scratch() / "calibration.json";
  tofnav::fuzz::put(file, tofnav::fuzz::text(data, size));
  if (auto raw = tofnav::sensor::read_azure_depth_intrinsics(file)) {
    if (raw->sensor_width <= 128 && raw->sensor_height <= 128)
      (void)tofnav::sensor::fit_azure_depth_camera(*raw, raw->sensor_width, raw->sensor_height);
  }
  (void)tofnav::sensor::read_intrinsics_json(file);
  return 0;
}
