#pragma once
// Image files of recordings and calibration sets: PNG through libpng (bit-exact, 16-bit grey
// for depth and amplitude, 8-bit grey for masks, 8-bit RGB for colour) and JPEG colour.
// Readers are strict: a file of another bit depth or channel count is an Error naming the file
// and what it holds, never a silent conversion. Truncated or corrupt files give an Error, never
// a crash. Writers are deterministic: the same image gives the same bytes (fixed zlib level and
// filter, no time or text chunks).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "core/image.hpp"
#include "core/result.hpp"

namespace tofnav::sensor {

/// What a PNG file's header says.
struct PngHeader {
  int width = 0, height = 0;
  int bit_depth = 0;  ///< 1, 2, 4, 8 or 16
  int channels = 0;   ///< 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA (palette images count as 3)
  bool palette = false;
};

/// The most bytes an image file may hold before it is refused unread, and what it is.
struct ReadLimit {
  std::size_t bytes = std::size_t{1} << 30;  ///< bytes
  std::string what = "an image file";        ///< named in the error
};
/// The limit for a width x height frame of `bytes_per_pixel`: twice its raw pixels (PNG's
/// stored blocks and filter bytes add under 1 %) plus 1 MiB for other chunks.
ReadLimit frame_read_limit(int width, int height, int bytes_per_pixel);

/// Reads only the header (first 33 bytes), e.g. to learn a frame size without decoding; refuses
/// a header claiming more pixels than the whole file could hold compressed.
Result<PngHeader> read_png_header(const std::filesystem::path& path);

/// 16-bit single-channel PNG (depth, amplitude).
Result<Image16> read_png16(const std::filesystem::path& path, const ReadLimit& limit = {});
Status write_png16(const std::filesystem::path& path, const Image16& image);

/// 8-bit single-channel PNG (object-id masks, 8-bit IR).
Result<Image8> read_png8(const std::filesystem::path& path, const ReadLimit& limit = {});
Status write_png8(const std::filesystem::path& path, const Image8& image);

/// Colour: 8-bit RGB PNG (libpng) or JPEG (.jpg/.jpeg, OpenCV), chosen by the file's
/// signature, not its name.
Result<ImageRgb> read_rgb(const std::filesystem::path& path, const ReadLimit& limit = {});
Status write_rgb_png(const std::filesystem::path& path, const ImageRgb& image);

/// The same decoders on bytes in memory; `name` is used in error messages.
Result<Image16> decode_png16(std::span<const std::uint8_t> bytes, const std::string& name);
Result<Image8> decode_png8(std::span<const std::uint8_t> bytes, const std::string& name);
Result<ImageRgb> decode_rgb(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace tofnav::sensor
