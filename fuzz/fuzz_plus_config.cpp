// The PLUS configuration / results reader of the `real` experiment (eval/real/plus_config.hpp).
#include "eval/real/plus_config.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = tofnav::fuzz::scratch() / "plus.xml";
  tofnav::fuzz::put(p, tofnav::fuzz::text(data, size));
  (void)tofnav::eval::plus_transform(p, "Phantom", "Reference");
  (void)tofnav::eval::plus_landmarks(p);
  return 0;
}
