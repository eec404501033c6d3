#include "net/igtl_image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tofnav::net {
namespace {

constexpr std::size_t kExtendedHeaderBytes = 12;  // header version 2: before the content

std::uint64_t read_be(const std::uint8_t* p, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i) v = (v << 8) | p[i];
  return v;
}

float read_float(const std::uint8_t* p, bool big_endian) {
  std::uint32_t bits = 0;
  for (int i = 0; i < 4; ++i) {
    const int shift = big_endian ? 8 * (3 - i) : 8 * i;
    bits |= static_cast<std::uint32_t>(p[i]) << shift;
  }
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

int scalar_bytes(int scalar_type) {
  switch (scalar_type) {
    case kIgtlInt8:
    case kIgtlUint8:
      return 1;
    case kIgtlInt16:
    case kIgtlUint16:
      return 2;
    case kIgtlInt32:
    case kIgtlUint32:
    case kIgtlFloat32:
      return 4;
    case kIgtlFloat64:
      return 8;
    default:
      return 0;
  }
}

/// Where the IMAGE content lies in the body: all of it (header version 1), or between the
/// extended header and the metadata (header version 2).
struct Content {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

Result<Content> image_content(const IgtlIncomingMessage& m, const std::string& who) {
  const std::vector<std::uint8_t>& b = m.body;
  if (m.header_version == 1) return Content{b.data(), b.size()};
  if (m.header_version != 2)
    return fail(who + ": header version " + std::to_string(m.header_version) +
                " (expected 1 or 2)");
  if (b.size() < kExtendedHeaderBytes)
    return fail(who + ": body of " + std::to_string(b.size()) +
                " bytes is shorter than the 12-byte extended header");
  const std::uint64_t ext = read_be(b.data(), 2), meta_header = read_be(b.data() + 2, 2),
                      meta = read_be(b.data() + 4, 4);
  if (ext < kExtendedHeaderBytes || ext > b.size())
    return fail(who + ": extended header size " + std::to_string(ext) + " (body " +
                std::to_string(b.size()) + " bytes, at least 12)");
  if (meta_header + meta > b.size() - ext)
    return fail(who + ": metadata of " + std::to_string(meta_header) + " + " +
                std::to_string(meta) + " bytes does not fit in the " +
                std::to_string(b.size() - ext) + " bytes after the extended header");
  return Content{b.data() + ext, static_cast<std::size_t>(b.size() - ext - meta_header - meta)};
}

/// The header fields that must hold before the pixels are read.
struct Layout {
  int width = 0, height = 0, scalar_type = 0;
  bool big_endian = true;
};

Status check_kinds(const std::uint8_t* h, const std::string& who, Layout& out) {
  const std::uint64_t version = read_be(h, 2);
  if (version != 1)
    return fail(who + ": image header version " + std::to_string(version) + " (expected 1)");
  const int components = h[2], scalar = h[3], endian = h[4], coord = h[5];
  if (components != 1)
    return fail(who + ": " + std::to_string(components) +
                " components per pixel not supported (depth and amplitude images have 1)");
  if (scalar != kIgtlUint8 && scalar != kIgtlUint16 && scalar != kIgtlFloat32)
    return fail(who + ": scalar type " + std::to_string(scalar) + " (" + igtl_scalar_name(scalar) +
                ") not supported (uint8, uint16, float32)");
  if (endian != 1 && endian != 2)
    return fail(who + ": endian " + std::to_string(endian) + " (expected 1 big or 2 little)");
  if (coord != 1 && coord != 2)
    return fail(who + ": coordinate system " + std::to_string(coord) +
                " (expected 1 RAS or 2 LPS)");
  out.scalar_type = scalar;
  out.big_endian = endian == 1;
  return ok_status();
}

std::string size_text(const std::uint64_t s[3]) {
  return std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" + std::to_string(s[2]);
}

Status check_geometry(const std::uint8_t* h, const std::string& who, Layout& out) {
  std::uint64_t size[3], offset[3], sub[3];
  for (int i = 0; i < 3; ++i) {
    size[i] = read_be(h + 6 + 2 * i, 2);
    offset[i] = read_be(h + 60 + 2 * i, 2);
    sub[i] = read_be(h + 66 + 2 * i, 2);
  }
  if (size[0] == 0 || size[1] == 0 || size[2] != 1)
    return fail(who + ": size " + size_text(size) +
                " (expected a 2-D image: width, height >= 1, one slice)");
  for (int i = 0; i < 12; ++i) {
    if (!std::isfinite(read_float(h + 12 + 4 * i, true)))
      return fail(who + ": orientation / origin matrix element " + std::to_string(i) +
                  " is not finite");
  }
  if (offset[0] || offset[1] || offset[2] || sub[0] != size[0] || sub[1] != size[1] ||
      sub[2] != size[2])
    return fail(who + ": sub-volume " + size_text(sub) + " at offset " + size_text(offset) +
                " of a " + size_text(size) + " image (only whole images are supported)");
  out.width = static_cast<int>(size[0]);
  out.height = static_cast<int>(size[1]);
  return ok_status();
}

void decode_pixels(const std::uint8_t* p, const Layout& l, IgtlImage& out) {
  const std::size_t n = static_cast<std::size_t>(l.width) * static_cast<std::size_t>(l.height);
  if (l.scalar_type == kIgtlFloat32) {
    out.floats = ImageF(l.width, l.height);
    for (std::size_t i = 0; i < n; ++i) out.floats.pixels[i] = read_float(p + 4 * i, l.big_endian);
    return;
  }
  out.integers = Image16(l.width, l.height);
  if (l.scalar_type == kIgtlUint8) {
    for (std::size_t i = 0; i < n; ++i) out.integers.pixels[i] = p[i];
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t a = p[2 * i], b = p[2 * i + 1];
    out.integers.pixels[i] = static_cast<std::uint16_t>(l.big_endian ? (a << 8) | b : (b << 8) | a);
  }
}

}  // namespace

const char* igtl_scalar_name(int scalar_type) {
  switch (scalar_type) {
    case kIgtlInt8:
      return "int8";
    case kIgtlUint8:
      return "uint8";
    case kIgtlInt16:
      return "int16";
    case kIgtlUint16:
      return "uint16";
    case kIgtlInt32:
      return "int32";
    case kIgtlUint32:
      return "uint32";
    case kIgtlFloat32:
      return "float32";
    case kIgtlFloat64:
      return "float64";
    default:
      return "unknown";
  }
}

Result<IgtlImage> parse_igtl_image(const IgtlIncomingMessage& message) {
  const std::string who = message.type + " '" + message.device_name + "'";
  if (message.type != "IMAGE") return fail(who + ": not an IMAGE message");
  auto content = image_content(message, who);
  if (!content) return content.take_error();
  if (content->size < kIgtlImageHeaderBytes)
    return fail(who + ": content of " + std::to_string(content->size) +
                " bytes is shorter than the 72-byte image header");
  const std::uint8_t* h = content->data;
  Layout layout;
  if (Status s = check_kinds(h, who, layout); !s) return s.take_error();
  if (Status s = check_geometry(h, who, layout); !s) return s.take_error();
  const std::uint64_t expected = static_cast<std::uint64_t>(layout.width) *
                                 static_cast<std::uint64_t>(layout.height) *
                                 static_cast<std::uint64_t>(scalar_bytes(layout.scalar_type));
  const std::uint64_t got = content->size - kIgtlImageHeaderBytes;
  if (got != expected)
    return fail(who + ": " + std::to_string(got) + " bytes of pixels, a " +
                std::to_string(layout.width) + "x" + std::to_string(layout.height) + " " +
                igtl_scalar_name(layout.scalar_type) + " image has " + std::to_string(expected) +
                (got < expected ? " (truncated)" : " (extra bytes)"));
  IgtlImage out;
  out.device_name = message.device_name;
  out.timestamp = message.timestamp;
  out.scalar_type = layout.scalar_type;
  decode_pixels(h + kIgtlImageHeaderBytes, layout, out);
  return out;
}

Result<DepthImage> igtl_depth_image(const IgtlImage& image, double depth_unit_mm) {
  if (image.scalar_type != kIgtlUint16 && image.scalar_type != kIgtlFloat32)
    return fail("IMAGE '" + image.device_name + "': depth of scalar type " +
                std::to_string(image.scalar_type) + " (" + igtl_scalar_name(image.scalar_type) +
                "), expected uint16 (mm) or float32 (mm)");
  if (image.scalar_type == kIgtlUint16 && depth_unit_mm == 1.0) return image.integers;
  DepthImage out(image.width(), image.height());
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    const double mm =
        image.scalar_type == kIgtlFloat32 ? image.floats.pixels[i] : image.integers.pixels[i];
    const double raw = std::isfinite(mm) && mm > 0 ? std::round(mm / depth_unit_mm) : 0.0;
    out.pixels[i] = raw >= 1 && raw <= 65535 ? static_cast<std::uint16_t>(raw) : 0;
  }
  return out;
}

Image16 igtl_amplitude_image(const IgtlImage& image) {
  if (image.scalar_type != kIgtlFloat32) return image.integers;
  Image16 out(image.width(), image.height());
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    const float v = image.floats.pixels[i];
    out.pixels[i] =
        std::isnan(v) ? 0 : static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0f, 65535.0f)));
  }
  return out;
}

double igtl_timestamp_s(std::uint64_t timestamp) {
  return static_cast<double>(timestamp >> 32) +
         static_cast<double>(timestamp & 0xffffffffu) / 4294967296.0;
}

}  // namespace tofnav::net
