// PCD (ascii, binary, binary_compressed through LZF), and LZF alone.
#include "fuzz_util.hpp"
#include "io/lzf.hpp"
#include "io/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view in = tofnav::fuzz::text(data, size);
  (void)tofnav::io::parse_pcd(in, "fuzz.pcd");
  std::string out;
  (void)tofnav::io::detail::lzf_decompress(in, out, 1u << 16);
  return 0;
}
