// Rig calibration, camera and board JSON.
#include "calib/board.hpp"
#include "calib/rig_calibration.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in = tofnav::fuzz::text(data, size);
  (void)tofnav::calib::parse_rig_calibration(in, "fuzz.json");
  (void)tofnav::calib::parse_camera(in, "fuzz.json");
  (void)tofnav::calib::parse_board(in, "fuzz.json");
  return 0;
}
