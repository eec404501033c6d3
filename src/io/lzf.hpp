#pragma once
// Internal: LZF decompression (Marc Lehmann's liblzf format, as PCL writes in
// `DATA binary_compressed`), by liblzf itself (Debian liblzf-dev), built with CHECK_INPUT: a
// run past the end of the input, a back-reference before the start of the output or output
// past the declared size is an error, never an out-of-bounds read or write.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tofnav::io::detail {

struct LzfError {
  std::string problem;
};

/// Decompresses `in` into exactly `out_size` bytes (PCL stores the size); any other outcome is an
/// error.
std::optional<LzfError> lzf_decompress(std::string_view in, std::string& out, std::size_t out_size);

/// Largest output any LZF stream of `in_size` bytes can produce (a 3-byte reference yields 264).
inline std::size_t lzf_max_output(std::size_t in_size) {
  return in_size / 3 * 264 + 264;
}

}  // namespace tofnav::io::detail
