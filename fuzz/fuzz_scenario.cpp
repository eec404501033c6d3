// Simulator scenario JSON (parsed, not rendered).
#include "fuzz_util.hpp"
#include "sim/simulator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)tofnav::sim::parse_scenario(tofnav::fuzz::text(data, size), "fuzz.json");
  return 0;
}
