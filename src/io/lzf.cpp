#include "io/lzf.hpp"

#include <cerrno>

#include <lzf.h>

namespace tofnav::io::detail {

std::optional<LzfError> lzf_decompress(std::string_view in, std::string& out,
                                       std::size_t out_size) {
  out.assign(out_size, '\0');
  if (in.empty()) {
    if (out_size == 0) return std::nullopt;
    return LzfError{"no compressed data for " + std::to_string(out_size) + " bytes"};
  }
  // One byte more than declared: a stream that decodes past the declared size is caught as
  // such, not as a stream that merely fills the buffer.
  std::string buffer(out_size + 1, '\0');
  errno = 0;
  const unsigned int n = ::lzf_decompress(in.data(), static_cast<unsigned int>(in.size()),
                                          buffer.data(), static_cast<unsigned int>(buffer.size()));
  if (n == 0) {
    if (errno == E2BIG) return LzfError{"decompresses past the declared size"};
    return LzfError{
        "corrupt LZF data (a run past the end of the data or a back-reference "
        "before the start of the output)"};
  }
  if (n > out_size) return LzfError{"decompresses past the declared size"};
  if (n < out_size) {
    return LzfError{"decompressed to " + std::to_string(n) + " of " + std::to_string(out_size) +
                    " bytes"};
  }
  out.assign(buffer, 0, out_size);
  return std::nullopt;
}

}  // namespace tofnav::io::detail
