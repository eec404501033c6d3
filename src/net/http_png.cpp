#include "net/http_png.hpp"

#include <png.h>

#include <cstring>

namespace tofnav::net {

Result<std::string> encode_grey_png(int width, int height, const std::vector<std::uint8_t>& grey) {
  if (width <= 0 || height <= 0 ||
      grey.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    return fail("png: a " + std::to_string(width) + " x " + std::to_string(height) +
                " image needs width*height bytes, got " + std::to_string(grey.size()));
  }
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_GRAY;
  image.flags = PNG_IMAGE_FLAG_FAST;
  png_alloc_size_t size = 0;  // first call: the size needed
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, grey.data(), 0, nullptr)) {
    return fail(std::string("png: cannot encode: ") + image.message);
  }
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&image, bytes.data(), &size, 0, grey.data(), 0, nullptr)) {
    return fail(std::string("png: cannot encode: ") + image.message);
  }
  bytes.resize(size);
  return bytes;
}

}  // namespace tofnav::net
