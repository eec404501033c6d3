#include "net/http_image_board.hpp"

#include <stdexcept>

#include "net/http_png.hpp"

namespace tofnav::net {

void ImageBoard::publish(int index, int width, int height, std::vector<std::uint8_t> grey) {
  if (width <= 0 || height <= 0 ||
      grey.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw std::invalid_argument("http image " + std::to_string(index) + ": " +
                                std::to_string(grey.size()) + " bytes for " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  auto image = std::make_shared<const Grey>(Grey{index, width, height, std::move(grey)});
  std::lock_guard lock(mutex_);
  latest_ = std::move(image);
}

Result<EncodedImage> ImageBoard::png() {
  std::shared_ptr<const Grey> image;
  {
    std::lock_guard lock(mutex_);
    if (!latest_) return fail("no image published yet");
    if (encoded_from_ == latest_) return encoded_;
    image = latest_;
  }
  // Encoded outside the lock: publishing never waits for an encoding. Two requests racing for a
  // new image may both encode it; the result is the same.
  auto bytes = encode_grey_png(image->width, image->height, image->pixels);
  if (!bytes) return bytes.take_error();
  EncodedImage encoded{image->index, std::make_shared<const std::string>(std::move(*bytes))};
  std::lock_guard lock(mutex_);
  if (latest_ == image) {
    encoded_from_ = image;
    encoded_ = encoded;
  }
  return encoded;
}

}  // namespace tofnav::net
