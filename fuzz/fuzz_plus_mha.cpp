// PLUS sequence metafiles (.mha header with tracker transforms).
#include "fuzz_util.hpp"
#include "io/plus_sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)tofnav::io::parse_plus_sequence(tofnav::fuzz::text(data, size), "fuzz.mha");
  return 0;
}
