#pragma once
// The newest grey image of the browser view and its PNG, encoded on the first request for it and
// kept until a newer image is published (so many viewers cost one encoding per image).

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace tofnav::net {

struct EncodedImage {
  int index = -1;                          ///< the published frame index
  std::shared_ptr<const std::string> png;  ///< the PNG file bytes
};

class ImageBoard {
 public:
  /// Stores the image as the newest; throws std::invalid_argument when grey is not width*height.
  void publish(int index, int width, int height, std::vector<std::uint8_t> grey);
  /// The newest image as PNG; an error before any image or when encoding fails.
  Result<EncodedImage> png();

 private:
  struct Grey {
    int index = 0;
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> pixels;
  };
  std::mutex mutex_;
  std::shared_ptr<const Grey> latest_;
  std::shared_ptr<const Grey> encoded_from_;  ///< the image `encoded_` holds
  EncodedImage encoded_;
};

}  // namespace tofnav::net
