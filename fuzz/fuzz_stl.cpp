// STL (ascii and binary).
#include "fuzz_util.hpp"
#include "io/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)tofnav::io::parse_stl(tofnav::fuzz::text(data, size), "fuzz.stl");
  return 0;
}
