#pragma once
// The body of an OpenIGTLink IMAGE message (image format version 1: a 72-byte image header, then
// the pixels), parsed and checked field by field before any of it is trusted: a 2-D image of one
// component, covering the whole image (no sub-volume), uint8, uint16 or float32. Pure (no
// sockets); a libFuzzer target drives it (fuzz/fuzz_igtl_image.cpp).

#include <cstdint>
#include <string>

#include "core/image.hpp"
#include "core/result.hpp"
#include "net/igtl_input_parser.hpp"

namespace tofnav::net {

inline constexpr std::size_t kIgtlImageHeaderBytes = 72;  ///< IMAGE's own header (format v1)

/// OpenIGTLink scalar type numbers (igtl_image.h).
enum IgtlScalarType : int {
  kIgtlInt8 = 2,
  kIgtlUint8 = 3,
  kIgtlInt16 = 4,
  kIgtlUint16 = 5,
  kIgtlInt32 = 6,
  kIgtlUint32 = 7,
  kIgtlFloat32 = 10,
  kIgtlFloat64 = 11,
};

/// "uint16", "float64", ...; "unknown" for a number that is no OpenIGTLink scalar type.
const char* igtl_scalar_name(int scalar_type);

/// A checked IMAGE: exactly one of `integers` (uint8 and uint16 pixels) and `floats` (float32)
/// holds the pixels, row-major, in host byte order.
struct IgtlImage {
  std::string device_name;
  std::uint64_t timestamp = 0;  ///< OpenIGTLink 32.32 fixed point, s since the Unix epoch
  int scalar_type = 0;          ///< kIgtlUint8, kIgtlUint16 or kIgtlFloat32
  Image16 integers;
  ImageF floats;

  int width() const { return floats.empty() ? integers.width : floats.width; }
  int height() const { return floats.empty() ? integers.height : floats.height; }
};

/// Parses the body of `message` (type IMAGE, header version 1 or 2). The error names the device
/// and the field: "IMAGE 'Depth': scalar type 11 (float64) not supported (uint8, uint16,
/// float32)".
Result<IgtlImage> parse_igtl_image(const IgtlIncomingMessage& message);

/// The depth image of a uint16 (mm) or float32 (mm) IMAGE as raw depth in `depth_unit_mm`
/// (value x unit = mm): non-finite, non-positive and out-of-range depths become 0 (invalid).
Result<DepthImage> igtl_depth_image(const IgtlImage& image, double depth_unit_mm);

/// The amplitude / IR image of a uint8, uint16 or float32 IMAGE (float32 rounded, clamped to
/// 0..65535, NaN = 0).
Image16 igtl_amplitude_image(const IgtlImage& image);

/// 32.32 fixed point -> seconds.
double igtl_timestamp_s(std::uint64_t timestamp);

}  // namespace tofnav::net
