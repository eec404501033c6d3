// Marker geometry JSON and Atracsys .ini: the first byte chooses the parser.
#include "drf/marker_geometry_io.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in = tofnav::fuzz::text(data, size);
  if (!in.empty() && in.front() == '[')
    (void)tofnav::drf::parse_atracsys_ini(in, "fuzz.ini", "fuzz");
  else
    (void)tofnav::drf::parse_marker_geometry_json(in, "fuzz.json");
  return 0;
}
