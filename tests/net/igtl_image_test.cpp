// IMAGE messages packed by the real libopenigtlink, read back by parse_igtl_image: pixels, byte
// orders, header versions, and every malformed field named in the format's terms. Also the
// igtl:// URI and the pairing of depth and amplitude by timestamp.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "net/igtl_image.hpp"
#include "net/igtl_image_pairing.hpp"
#include "net/igtl_image_server.hpp"
#include "net/igtl_messages.hpp"
#include "net/igtl_source_uri.hpp"

namespace tofnav::net {
namespace {

using test::Bytes;
using test::ImageSpec;
using test::pack_image;

/// The one message in `bytes`, framed and CRC-checked by the input parser.
IgtlIncomingMessage framed(const Bytes& bytes) {
  IgtlInputParser parser(1u << 24);
  auto messages = parser.feed(bytes.data(), bytes.size());
  EXPECT_TRUE(messages) << messages.error();
  if (!messages || messages->size() != 1) return {};
  return messages->front();
}

Image16 ramp(int w, int h) {
  Image16 image(w, h);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = static_cast<std::uint16_t>(700 + 37 * i);
  return image;
}

std::string error_of(const ImageSpec& spec) {
  auto image = parse_igtl_image(framed(pack_image(spec)));
  EXPECT_FALSE(image) << "accepted";
  return image ? std::string() : image.error();
}

TEST(IgtlImage, Uint16PixelsTimestampAndNameComeBackAsSent) {
  const Image16 sent = ramp(5, 4);
  auto image = parse_igtl_image(framed(test::pack_image16("Depth", sent, 1234.5)));
  ASSERT_TRUE(image) << image.error();
  EXPECT_EQ(image->device_name, "Depth");
  EXPECT_EQ(image->scalar_type, kIgtlUint16);
  EXPECT_EQ(image->integers, sent);
  EXPECT_NEAR(igtl_timestamp_s(image->timestamp), 1234.5, 1e-6);
  auto depth = igtl_depth_image(*image, 1.0);
  ASSERT_TRUE(depth);
  EXPECT_EQ(*depth, sent);
  auto quarter = igtl_depth_image(*image, 0.25);  // mm -> raw units of 0.25 mm
  ASSERT_TRUE(quarter);
  EXPECT_EQ(quarter->pixels[3], 4 * sent.pixels[3]);
}

TEST(IgtlImage, BigEndianPixelsAreReadInTheirOrder) {
  ImageSpec s;
  s.width = 2;
  s.height = 1;
  s.big_endian = true;
  s.raw = {0x01, 0x02, 0xab, 0xcd};
  auto image = parse_igtl_image(framed(pack_image(s)));
  ASSERT_TRUE(image) << image.error();
  EXPECT_EQ(image->integers.pixels, (std::vector<std::uint16_t>{0x0102, 0xabcd}));
}

TEST(IgtlImage, Float32DepthInMillimetresBecomesRawDepthInvalidValuesZero) {
  const std::vector<float> mm = {812.4f, std::nanf(""), -3.0f, 0.0f, 70000.0f, 1.6f};
  ImageSpec s;
  s.width = 3;
  s.height = 2;
  s.scalar_type = igtl::ImageMessage::TYPE_FLOAT32;
  s.raw.resize(mm.size() * 4);
  std::memcpy(s.raw.data(), mm.data(), s.raw.size());  // little-endian host
  auto image = parse_igtl_image(framed(pack_image(s)));
  ASSERT_TRUE(image) << image.error();
  auto depth = igtl_depth_image(*image, 1.0);
  ASSERT_TRUE(depth) << depth.error();
  EXPECT_EQ(depth->pixels, (std::vector<std::uint16_t>{812, 0, 0, 0, 0, 2}));
  const Image16 amplitude = igtl_amplitude_image(*image);
  EXPECT_EQ(amplitude.pixels, (std::vector<std::uint16_t>{812, 0, 0, 0, 65535, 2}));
}

TEST(IgtlImage, HeaderVersion2ContentIsFoundBehindTheExtendedHeader) {
  const Image16 sent = ramp(3, 3);
  const Bytes v2 = igtl_to_header_version_2(test::pack_image16("Depth", sent, 7));
  const IgtlIncomingMessage m = framed(v2);
  ASSERT_EQ(m.header_version, 2);
  auto image = parse_igtl_image(m);
  ASSERT_TRUE(image) << image.error();
  EXPECT_EQ(image->integers, sent);
}

TEST(IgtlImage, UnsupportedScalarTypesAreNamed) {
  ImageSpec s;
  s.scalar_type = igtl::ImageMessage::TYPE_FLOAT64;
  EXPECT_EQ(error_of(s),
            "IMAGE 'Depth': scalar type 11 (float64) not supported (uint8, uint16, float32)");
  s.scalar_type = igtl::ImageMessage::TYPE_UINT32;
  EXPECT_NE(error_of(s).find("scalar type 7 (uint32) not supported"), std::string::npos);
  s.scalar_type = igtl::ImageMessage::TYPE_INT16;
  EXPECT_NE(error_of(s).find("scalar type 4 (int16)"), std::string::npos);
}

TEST(IgtlImage, VolumesVectorsAndSubVolumesAreRejected) {
  ImageSpec volume;
  volume.depth = 2;
  EXPECT_NE(error_of(volume).find("size 4x3x2 (expected a 2-D image"), std::string::npos);
  ImageSpec rgb;
  rgb.scalar_type = igtl::ImageMessage::TYPE_UINT8;
  rgb.components = 3;
  EXPECT_NE(error_of(rgb).find("3 components per pixel not supported"), std::string::npos);
  ImageSpec part;
  part.sub_width = 2;
  EXPECT_NE(error_of(part).find("sub-volume 2x3x1 at offset 0x0x0 of a 4x3x1 image"),
            std::string::npos);
}

TEST(IgtlImage, TruncatedAndOversizedPixelDataIsMeasuredAgainstTheHeader) {
  const IgtlIncomingMessage good = framed(pack_image(ImageSpec{}));
  ASSERT_EQ(good.body.size(), 72u + 4 * 3 * 2);
  IgtlIncomingMessage cut = good;
  cut.body.resize(72 + 10);
  auto a = parse_igtl_image(cut);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error(), "IMAGE 'Depth': 10 bytes of pixels, a 4x3 uint16 image has 24 (truncated)");
  IgtlIncomingMessage extra = good;
  extra.body.push_back(0);
  auto b = parse_igtl_image(extra);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().find("25 bytes of pixels, a 4x3 uint16 image has 24 (extra bytes)"),
            std::string::npos);
  IgtlIncomingMessage header_only = good;
  header_only.body.resize(40);
  auto c = parse_igtl_image(header_only);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().find("40 bytes is shorter than the 72-byte image header"), std::string::npos);
}

TEST(IgtlImage, EveryHeaderFieldOutOfItsRangeIsNamed) {
  const IgtlIncomingMessage good = framed(pack_image(ImageSpec{}));
  struct Case {
    std::size_t offset;
    std::uint8_t value;
    const char* says;
  };
  for (const Case& c : {Case{1, 2, "image header version 2 (expected 1)"},
                        Case{4, 0, "endian 0 (expected 1 big or 2 little)"},
                        Case{5, 9, "coordinate system 9 (expected 1 RAS or 2 LPS)"},
                        Case{3, 9, "scalar type 9 (unknown)"}, Case{7, 0, "size 0x3x1"},
                        Case{12, 0xff, "matrix element 0 is not finite"},
                        Case{61, 1, "sub-volume 4x3x1 at offset 1x0x0"}}) {
    IgtlIncomingMessage m = good;
    m.body[c.offset] = c.value;
    if (c.offset == 12) m.body[13] = 0xc0;  // 0xffc0...: a NaN
    auto image = parse_igtl_image(m);
    ASSERT_FALSE(image) << c.says;
    EXPECT_NE(image.error().find(c.says), std::string::npos) << image.error();
  }
}

TEST(IgtlImage, ABrokenExtendedHeaderIsNamed) {
  IgtlIncomingMessage m = framed(igtl_to_header_version_2(pack_image(ImageSpec{})));
  m.body[4] = 0x7f;  // METADATA_SIZE far beyond the body
  auto image = parse_igtl_image(m);
  ASSERT_FALSE(image);
  EXPECT_NE(image.error().find("metadata of 2 + "), std::string::npos) << image.error();
  m.body.resize(8);
  EXPECT_NE(parse_igtl_image(m).error().find("shorter than the 12-byte extended header"),
            std::string::npos);
}

TEST(IgtlImage, Uint8DepthIsRefusedButServesAsAmplitude) {
  ImageSpec s;
  s.scalar_type = igtl::ImageMessage::TYPE_UINT8;
  s.raw = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 255};
  auto image = parse_igtl_image(framed(pack_image(s)));
  ASSERT_TRUE(image) << image.error();
  auto depth = igtl_depth_image(*image, 1.0);
  ASSERT_FALSE(depth);
  EXPECT_NE(depth.error().find("scalar type 3 (uint8), expected uint16 (mm) or float32 (mm)"),
            std::string::npos);
  EXPECT_EQ(igtl_amplitude_image(*image).pixels.back(), 255);
}

TEST(IgtlSourceUri, TheDocumentedFormsParse) {
  auto a = parse_igtl_uri("igtl://127.0.0.1:18944?depth=Depth");
  ASSERT_TRUE(a) << a.error();
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 18944);
  EXPECT_EQ(a->depth, "Depth");
  EXPECT_EQ(a->amplitude, "");
  auto b = parse_igtl_uri("igtl://plus-host:18945?amplitude=IR_Image&depth=Depth_Image");
  ASSERT_TRUE(b) << b.error();
  EXPECT_EQ(b->host, "plus-host");
  EXPECT_EQ(b->amplitude, "IR_Image");
  EXPECT_EQ(b->depth, "Depth_Image");
}

TEST(IgtlSourceUri, BadUrisSayWhatIsWrong) {
  struct Case {
    const char* uri;
    const char* says;
  };
  for (const Case& c : {
           Case{"http://x:1?depth=D", "does not start with igtl://"},
           Case{"igtl://host?depth=D", "no port"},
           Case{"igtl://host:0?depth=D", "port '0' is not a number in 1..65535"},
           Case{"igtl://host:99999?depth=D", "port '99999'"},
           Case{"igtl://host:12ab?depth=D", "port '12ab'"},
           Case{"igtl://:5?depth=D", "no host"},
           Case{"igtl://host:5", "no ?depth=NAME"},
           Case{"igtl://host:5?amplitude=A", "no depth=NAME"},
           Case{"igtl://host:5?depth=", "depth has no device name"},
           Case{"igtl://host:5?depth=D&color=C", "unknown key 'color'"},
           Case{"igtl://host:5?depth=D&depth=E", "depth given twice"},
           Case{"igtl://host:5?depth=D&", "ends with '&'"},
           Case{"igtl://host:5?depth=D&amplitude=D", "name the same device"},
           Case{"igtl://host:5?depth=ABCDEFGHIJKLMNOPQRSTU", "longer than the 20 bytes"},
       }) {
    auto r = parse_igtl_uri(c.uri);
    ASSERT_FALSE(r) << c.uri;
    EXPECT_NE(r.error().find(c.says), std::string::npos) << c.uri << ": " << r.error();
    EXPECT_NE(r.error().find(c.uri), std::string::npos) << "names the URI: " << r.error();
  }
}

IgtlImage image_at(double t_s, std::uint16_t value) {
  IgtlImage m;
  m.timestamp = (static_cast<std::uint64_t>(t_s) << 32) |
                static_cast<std::uint64_t>((t_s - std::floor(t_s)) * 4294967296.0);
  m.scalar_type = kIgtlUint16;
  m.integers = Image16(1, 1, value);
  return m;
}

TEST(IgtlImagePairing, AmplitudeJoinsTheDepthOfItsTimestampInEitherOrder) {
  IgtlImagePairer pairer({.with_amplitude = true});
  EXPECT_FALSE(pairer.add(image_at(10.0, 1), true));
  auto first = pairer.add(image_at(10.0, 2), false);  // depth first
  ASSERT_TRUE(first);
  EXPECT_EQ(first->depth.integers.pixels[0], 1);
  EXPECT_EQ(first->amplitude->integers.pixels[0], 2);
  EXPECT_FALSE(pairer.add(image_at(10.5, 4), false));  // amplitude first
  auto second = pairer.add(image_at(10.5, 3), true);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->depth.integers.pixels[0], 3);
  EXPECT_EQ(second->amplitude->integers.pixels[0], 4);
  EXPECT_NEAR(second->timestamp_s, 10.5, 1e-9);
  EXPECT_EQ(pairer.dropped(), 0u);
}

TEST(IgtlImagePairing, AnImageWithoutItsPartnerIsDroppedNotPairedWithANeighbour) {
  IgtlImagePairer pairer({.with_amplitude = true});
  EXPECT_FALSE(pairer.add(image_at(1.0, 1), true));   // its amplitude never comes
  EXPECT_FALSE(pairer.add(image_at(2.0, 2), false));  // its depth never comes
  EXPECT_FALSE(pairer.add(image_at(3.0, 3), true));
  auto pair = pairer.add(image_at(3.0, 4), false);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->depth.integers.pixels[0], 3);
  EXPECT_EQ(pair->amplitude->integers.pixels[0], 4);
  EXPECT_EQ(pairer.dropped(), 2u);
}

TEST(IgtlImagePairing, WithoutAmplitudeEveryDepthIsAFrameAndOtherImagesAreIgnored) {
  IgtlImagePairer pairer({.with_amplitude = false});
  EXPECT_TRUE(pairer.add(image_at(1.0, 1), true));
  EXPECT_FALSE(pairer.add(image_at(1.0, 2), false));
}

}  // namespace
}  // namespace tofnav::net
