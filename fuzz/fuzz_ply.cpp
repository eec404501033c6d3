// PLY (ascii and binary, both byte orders).
#include "fuzz_util.hpp"
#include "io/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)tofnav::io::parse_ply(tofnav::fuzz::text(data, size), "fuzz.ply");
  return 0;
}
