#pragma once
// 8-bit grey images to PNG bytes (libpng's simplified API, fast compression: a 640 x 576 frame
// is encoded on request while the view polls at up to 10 images per second).

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace tofnav::net {

/// PNG file bytes of a row-major width x height grey image.
Result<std::string> encode_grey_png(int width, int height, const std::vector<std::uint8_t>& grey);

}  // namespace tofnav::net
