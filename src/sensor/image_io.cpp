#include "sensor/image_io.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <new>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sensor/file_util.hpp"
#include "sensor/png_codec.hpp"

namespace tofnav::sensor {
namespace {

const char* color_type_name(int color_type) {
  switch (color_type) {
    case 0:
      return "grey";
    case 2:
      return "RGB";
    case 3:
      return "palette";
    case 4:
      return "grey+alpha";
    case 6:
      return "RGBA";
    default:
      return "unknown colour type";
  }
}

// Deflate expands at most ~1032:1, so a header promising far more pixels than the file can hold
// is corrupt: refuse it before allocating or sizing anything by it.
Status check_claim(std::uint32_t width, std::uint32_t height, int bits_per_pixel,
                   std::size_t file_bytes, const std::string& name) {
  const double raw_bytes =
      (static_cast<double>(width) * bits_per_pixel / 8.0 + 1) * static_cast<double>(height);
  if (raw_bytes <= 1100.0 * static_cast<double>(file_bytes) + 65536.0) return ok_status();
  return fail(name + ": header says " + std::to_string(width) + "x" + std::to_string(height) +
              " pixels, more than a " + std::to_string(file_bytes) +
              "-byte file can hold (corrupt or truncated)");
}

template <class Pixel>
std::uint8_t* allocate_pixels(void* context, std::size_t bytes) {
  auto* image = static_cast<Image<Pixel>*>(context);
  if (bytes != image->size() * sizeof(Pixel)) return nullptr;
  return reinterpret_cast<std::uint8_t*>(image->pixels.data());
}

/// Decodes a PNG of exactly `bit_depth` bits and `channels` channels into `Image<Pixel>`.
template <class Pixel>
Result<Image<Pixel>> decode_png(std::span<const std::uint8_t> bytes, const std::string& name,
                                int bit_depth, int channels, const char* wanted) {
  detail::PngReadJob header;
  header.data = bytes.data();
  header.size = bytes.size();
  header.header_only = true;
  if (!detail::png_read_job(&header)) return fail(name + ": " + header.message);
  if (header.bit_depth != bit_depth || header.color_type != (channels == 3 ? 2 : 0)) {
    return fail(name + ": " + std::to_string(header.bit_depth) + "-bit " +
                color_type_name(header.color_type) + " PNG, expected " + wanted);
  }
  // Deflate expands at most ~1032:1, so a header promising far more pixels than the file can
  // hold is corrupt: refuse it before allocating (a flipped IHDR bit could ask for 512 MB).
  if (Status s = check_claim(header.width, header.height, channels * bit_depth, bytes.size(), name);
      !s)
    return s.take_error();
  Image<Pixel> image;
  try {
    image = Image<Pixel>(static_cast<int>(header.width), static_cast<int>(header.height));
  } catch (const std::bad_alloc&) {
    return fail(name + ": out of memory for " + std::to_string(header.width) + "x" +
                std::to_string(header.height) + " pixels");
  }
  detail::PngReadJob job;
  job.data = bytes.data();
  job.size = bytes.size();
  job.want_bit_depth = bit_depth;
  job.want_channels = channels;
  job.allocate = allocate_pixels<Pixel>;
  job.context = &image;
  if (!detail::png_read_job(&job)) {
    return fail(name + ": corrupt PNG at byte " + std::to_string(job.position) + ": " +
                job.message);
  }
  return image;
}

bool append_bytes(void* context, const std::uint8_t* data, std::size_t size) {
  try {
    auto* out = static_cast<std::vector<std::uint8_t>*>(context);
    out->insert(out->end(), data, data + size);
    return true;
  } catch (...) {
    return false;
  }
}

template <class Pixel>
Status encode_and_write(const std::filesystem::path& path, const Image<Pixel>& image, int bit_depth,
                        int channels) {
  if (image.empty() || image.width <= 0 || image.height <= 0)
    return fail(path.string() + ": cannot write an empty image");
  std::vector<std::uint8_t> encoded;
  encoded.reserve(image.size() * sizeof(Pixel) / 2 + 1024);
  detail::PngWriteJob job;
  job.pixels = reinterpret_cast<const std::uint8_t*>(image.pixels.data());
  job.width = static_cast<std::uint32_t>(image.width);
  job.height = static_cast<std::uint32_t>(image.height);
  job.bit_depth = bit_depth;
  job.channels = channels;
  job.append = append_bytes;
  job.context = &encoded;
  if (!detail::png_write_job(&job)) return fail(path.string() + ": PNG encoding: " + job.message);
  return write_file(path, encoded);
}

bool is_jpeg(std::span<const std::uint8_t> b) {
  return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}

/// Width and height from the first start-of-frame marker, or {0, 0} when none is found.
std::pair<int, int> jpeg_size(std::span<const std::uint8_t> b) {
  std::size_t p = 2;
  while (p + 4 <= b.size()) {
    if (b[p] != 0xFF) return {0, 0};
    const std::uint8_t marker = b[p + 1];
    if (marker == 0xFF) {
      ++p;
      continue;
    }
    const std::size_t length = (std::size_t(b[p + 2]) << 8) | b[p + 3];
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof && p + 9 <= b.size()) return {(b[p + 7] << 8) | b[p + 8], (b[p + 5] << 8) | b[p + 6]};
    if (marker == 0xDA) return {0, 0};  // start of scan before any frame header
    p += 2 + length;
  }
  return {0, 0};
}

Result<ImageRgb> decode_jpeg(std::span<const std::uint8_t> bytes, const std::string& name) {
  // Refuse absurd sizes before OpenCV allocates them (a flipped bit can ask for gigabytes).
  const auto [w, h] = jpeg_size(bytes);
  if (w <= 0 || h <= 0) return fail(name + ": corrupt JPEG (no frame header)");
  if (w > 16384 || h > 16384 || double(w) * h > double(1 << 26))
    return fail(name + ": JPEG of " + std::to_string(w) + "x" + std::to_string(h) +
                " pixels is too large");
  // libjpeg fills a truncated image with grey and only warns: require the end-of-image marker.
  std::size_t end = bytes.size();
  while (end > 2 && bytes[end - 1] == 0) --end;  // tolerate zero padding after EOI
  if (end < 4 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9)
    return fail(name + ": truncated JPEG (no end-of-image marker)");
  cv::Mat decoded;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                      const_cast<std::uint8_t*>(bytes.data()));
    decoded = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return fail(name + ": corrupt JPEG: " + e.what());
  }
  if (decoded.empty()) return fail(name + ": corrupt JPEG (OpenCV cannot decode it)");
  if (decoded.type() != CV_8UC3) {
    return fail(name + ": JPEG with " + std::to_string(decoded.channels()) +
                " channel(s), expected 8-bit colour");
  }
  ImageRgb image(decoded.cols, decoded.rows);
  for (int y = 0; y < decoded.rows; ++y) {
    const auto* bgr = decoded.ptr<std::uint8_t>(y);
    Rgb8* out = image.row(y);
    for (int x = 0; x < decoded.cols; ++x) out[x] = {bgr[3 * x + 2], bgr[3 * x + 1], bgr[3 * x]};
  }
  return image;
}

}  // namespace

ReadLimit frame_read_limit(int width, int height, int bytes_per_pixel) {
  ReadLimit limit;
  limit.bytes = 2 * static_cast<std::size_t>(std::max(width, 0)) *
                    static_cast<std::size_t>(std::max(height, 0)) *
                    static_cast<std::size_t>(std::max(bytes_per_pixel, 1)) +
                (std::size_t{1} << 20);
  limit.what = "a " + std::to_string(width) + "x" + std::to_string(height) + " frame";
  return limit;
}

Result<PngHeader> read_png_header(const std::filesystem::path& path) {
  auto bytes = read_file(path, 64);
  if (!bytes) return bytes.take_error();
  detail::PngReadJob job;
  job.data = bytes->data();
  job.size = bytes->size();
  job.header_only = true;
  if (!detail::png_read_job(&job)) return fail(path.string() + ": " + job.message);
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path, ec);
  if (ec) return fail(path.string() + ": " + ec.message());
  const int channels = job.color_type == 0   ? 1
                       : job.color_type == 4 ? 2
                       : job.color_type == 6 ? 4
                                             : 3;
  if (Status s =
          check_claim(job.width, job.height, channels * job.bit_depth, file_bytes, path.string());
      !s)
    return s.take_error();
  PngHeader h;
  h.width = static_cast<int>(job.width);
  h.height = static_cast<int>(job.height);
  h.bit_depth = job.bit_depth;
  h.palette = job.color_type == 3;
  h.channels = channels;
  return h;
}

Result<Image16> decode_png16(std::span<const std::uint8_t> bytes, const std::string& name) {
  return decode_png<std::uint16_t>(bytes, name, 16, 1, "16-bit grey");
}

Result<Image8> decode_png8(std::span<const std::uint8_t> bytes, const std::string& name) {
  return decode_png<std::uint8_t>(bytes, name, 8, 1, "8-bit grey");
}

Result<ImageRgb> decode_rgb(std::span<const std::uint8_t> bytes, const std::string& name) {
  static_assert(sizeof(Rgb8) == 3, "Rgb8 must be packed for PNG decoding");
  if (is_jpeg(bytes)) return decode_jpeg(bytes, name);
  return decode_png<Rgb8>(bytes, name, 8, 3, "8-bit RGB");
}

Result<Image16> read_png16(const std::filesystem::path& path, const ReadLimit& limit) {
  auto bytes = read_whole_file(path, limit.bytes, limit.what);
  if (!bytes) return bytes.take_error();
  return decode_png16(*bytes, path.string());
}

Result<Image8> read_png8(const std::filesystem::path& path, const ReadLimit& limit) {
  auto bytes = read_whole_file(path, limit.bytes, limit.what);
  if (!bytes) return bytes.take_error();
  return decode_png8(*bytes, path.string());
}

Result<ImageRgb> read_rgb(const std::filesystem::path& path, const ReadLimit& limit) {
  auto bytes = read_whole_file(path, limit.bytes, limit.what);
  if (!bytes) return bytes.take_error();
  return decode_rgb(*bytes, path.string());
}

Status write_png16(const std::filesystem::path& path, const Image16& image) {
  return encode_and_write(path, image, 16, 1);
}

Status write_png8(const std::filesystem::path& path, const Image8& image) {
  return encode_and_write(path, image, 8, 1);
}

Status write_rgb_png(const std::filesystem::path& path, const ImageRgb& image) {
  return encode_and_write(path, image, 8, 3);
}

}  // namespace tofnav::sensor
