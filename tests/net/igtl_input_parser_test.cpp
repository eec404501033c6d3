// IgtlInputParser on crafted bytes: messages packed by libopenigtlink itself (the independent
// truth for the format), then cut, concatenated and corrupted.

#include <gtest/gtest.h>

#include <igtlStatusMessage.h>
#include <igtlStringMessage.h>
#include <igtl_util.h>

#include <cstdint>
#include <random>
#include <vector>

#include "net/igtl_input_parser.hpp"
#include "net/igtl_messages.hpp"

namespace tofnav::net {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes library_bytes(igtl::MessageBase& message) {
  message.Pack();
  const auto* p = static_cast<const std::uint8_t*>(message.GetPackPointer());
  return Bytes(p, p + message.GetPackSize());
}

Bytes get_status_bytes() {
  igtl::GetStatusMessage::Pointer message = igtl::GetStatusMessage::New();
  message->SetDeviceName("Slicer");
  return library_bytes(*message);
}

Bytes string_bytes(const std::string& text) {
  igtl::StringMessage::Pointer message = igtl::StringMessage::New();
  message->SetDeviceName("Note");
  message->SetString(text.c_str());
  return library_bytes(*message);
}

void put_be64(Bytes& bytes, std::size_t offset, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) bytes[offset + i] = static_cast<std::uint8_t>(v >> (56 - 8 * i));
}

Bytes custom_message(const std::string& type, const Bytes& body) {
  Bytes out(58, 0);
  out[1] = 1;  // header version 1
  std::copy(type.begin(), type.end(), out.begin() + 2);
  put_be64(out, 42, body.size());
  put_be64(out, 50,
           crc64(const_cast<std::uint8_t*>(body.data()), body.size(), crc64(nullptr, 0, 0)));
  out.insert(out.end(), body.begin(), body.end());
  return out;
}

TEST(IgtlInputParser, AMessageFedByteByByteComesOutOnceWithItsFields) {
  const Bytes bytes = string_bytes("hello");
  IgtlInputParser parser(1 << 20);
  std::vector<IgtlIncomingMessage> all;
  for (std::uint8_t b : bytes) {
    auto got = parser.feed(&b, 1);
    ASSERT_TRUE(got.ok()) << got.error();
    all.insert(all.end(), got->begin(), got->end());
  }
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].header_version, 1);
  EXPECT_EQ(all[0].type, "STRING");
  EXPECT_EQ(all[0].device_name, "Note");
  EXPECT_EQ(all[0].body.size(), bytes.size() - 58);  // STRING body: encoding, length, text
  EXPECT_EQ(parser.pending_bytes(), 0u);
}

TEST(IgtlInputParser, SeveralMessagesInOneChunkAllComeOutInOrder) {
  Bytes bytes = get_status_bytes();
  const Bytes text = string_bytes("x");
  bytes.insert(bytes.end(), text.begin(), text.end());
  const Bytes status = get_status_bytes();
  bytes.insert(bytes.end(), status.begin(), status.begin() + 30);  // half a third one
  IgtlInputParser parser(1 << 20);
  auto got = parser.feed(bytes.data(), bytes.size());
  ASSERT_TRUE(got.ok()) << got.error();
  ASSERT_EQ(got->size(), 2u);
  EXPECT_EQ((*got)[0].type, "GET_STATUS");
  EXPECT_TRUE((*got)[0].body.empty());
  EXPECT_EQ((*got)[1].type, "STRING");
  EXPECT_EQ(parser.pending_bytes(), 30u);
  auto rest = parser.feed(status.data() + 30, status.size() - 30);
  ASSERT_TRUE(rest.ok()) << rest.error();
  ASSERT_EQ(rest->size(), 1u);
  EXPECT_EQ((*rest)[0].type, "GET_STATUS");
}

TEST(IgtlInputParser, AnUnknownTypeIsReturnedWithItsBodyAndTheNextMessageFollows) {
  Bytes bytes = custom_message("TOFNAV_XYZ", Bytes(1000, 0xab));
  const Bytes status = get_status_bytes();
  bytes.insert(bytes.end(), status.begin(), status.end());
  IgtlInputParser parser(1 << 20);
  auto got = parser.feed(bytes.data(), bytes.size());
  ASSERT_TRUE(got.ok()) << got.error();
  ASSERT_EQ(got->size(), 2u);
  EXPECT_EQ((*got)[0].type, "TOFNAV_XYZ");
  EXPECT_EQ((*got)[0].body, Bytes(1000, 0xab));
  EXPECT_EQ((*got)[1].type, "GET_STATUS");
}

TEST(IgtlInputParser, AWrongCrcIsAnErrorNamingTheCrcAndTheStreamStaysBroken) {
  Bytes bytes = string_bytes("some text");
  bytes.back() ^= 0x01;
  IgtlInputParser parser(1 << 20);
  auto got = parser.feed(bytes.data(), bytes.size());
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.error().find("CRC"), std::string::npos) << got.error();
  EXPECT_NE(got.error().find("STRING"), std::string::npos) << got.error();
  const Bytes good = get_status_bytes();
  auto after = parser.feed(good.data(), good.size());
  EXPECT_FALSE(after.ok());
}

TEST(IgtlInputParser, ABodySizeOf2To63IsRejectedFromTheHeaderAlone) {
  Bytes header = get_status_bytes();
  put_be64(header, 42, std::uint64_t{1} << 63);
  IgtlInputParser parser(1 << 20);
  auto got = parser.feed(header.data(), header.size());  // no body follows: decided at once
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.error().find("body size 9223372036854775808"), std::string::npos) << got.error();
}

TEST(IgtlInputParser, ABodyOneByteOverTheLimitIsRejectedAndOneAtTheLimitAccepted) {
  IgtlInputParser strict(99);
  const Bytes over = custom_message("BLOB", Bytes(100, 1));
  EXPECT_FALSE(strict.feed(over.data(), over.size()).ok());
  IgtlInputParser fits(100);
  auto got = fits.feed(over.data(), over.size());
  ASSERT_TRUE(got.ok()) << got.error();
  EXPECT_EQ(got->size(), 1u);
}

TEST(IgtlInputParser, AnUnknownHeaderVersionIsAnErrorNamingTheVersion) {
  Bytes bytes = get_status_bytes();
  bytes[0] = 0x12;
  bytes[1] = 0x34;
  IgtlInputParser parser(1 << 20);
  auto got = parser.feed(bytes.data(), bytes.size());
  ASSERT_FALSE(got.ok());
  EXPECT_NE(got.error().find("version 4660"), std::string::npos) << got.error();
}

TEST(IgtlInputParser, AnEmptyOrNonPrintableTypeNameIsAnError) {
  for (std::uint8_t first : {std::uint8_t{0}, std::uint8_t{0x07}, std::uint8_t{0xc3}}) {
    Bytes bytes = get_status_bytes();
    bytes[2] = first;
    IgtlInputParser parser(1 << 20);
    auto got = parser.feed(bytes.data(), bytes.size());
    ASSERT_FALSE(got.ok()) << "type byte " << int(first);
    EXPECT_NE(got.error().find("type name"), std::string::npos) << got.error();
  }
}

TEST(IgtlInputParser, AVersion2MessageOfOurPackerParsesWithItsWholeBody) {
  const Bytes v2 = pack_igtl_string("CupAngles", "{\"a\": 1}", 1.5, 2);
  IgtlInputParser parser(1 << 20);
  auto got = parser.feed(v2.data(), v2.size());
  ASSERT_TRUE(got.ok()) << got.error();
  ASSERT_EQ(got->size(), 1u);
  EXPECT_EQ((*got)[0].header_version, 2);
  EXPECT_EQ((*got)[0].device_name, "CupAngles");
  EXPECT_EQ((*got)[0].body.size(), v2.size() - 58);
  EXPECT_EQ((*got)[0].timestamp >> 32, 1u);  // 1.5 s: 1 second, half a second of fraction
  EXPECT_NEAR(static_cast<double>((*got)[0].timestamp & 0xffffffffu) / 4294967296.0, 0.5, 1e-9);
}

/// A stream of library-packed messages of assorted types and sizes, and their types in order.
Bytes a_valid_stream(std::vector<std::string>& types) {
  Bytes stream;
  for (int i = 0; i < 30; ++i) {
    Bytes one = i % 3 == 0   ? get_status_bytes()
                : i % 3 == 1 ? string_bytes(std::string(static_cast<std::size_t>(i * 37), 'z'))
                             : custom_message("BLOB", Bytes(static_cast<std::size_t>(i * 11), 7));
    types.push_back(i % 3 == 0 ? "GET_STATUS" : i % 3 == 1 ? "STRING" : "BLOB");
    stream.insert(stream.end(), one.begin(), one.end());
  }
  return stream;
}

TEST(IgtlInputParser, AnyChunkingOfAValidStreamGivesTheSameMessagesInOrder) {
  std::vector<std::string> expected;
  const Bytes stream = a_valid_stream(expected);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    IgtlInputParser parser(1 << 20);
    std::vector<std::string> types;
    std::size_t at = 0;
    while (at < stream.size()) {
      const std::size_t n = std::min(stream.size() - at, std::size_t{1} + rng() % 300);
      auto got = parser.feed(stream.data() + at, n);
      ASSERT_TRUE(got.ok()) << got.error();
      for (const auto& message : *got) types.push_back(message.type);
      at += n;
    }
    ASSERT_EQ(types, expected) << "trial " << trial;
    EXPECT_EQ(parser.pending_bytes(), 0u);
  }
}

TEST(IgtlInputParser, MutatedStreamsEndInAnErrorOrMessagesNeverInACrash) {
  std::vector<std::string> types;
  const Bytes stream = a_valid_stream(types);
  std::mt19937 rng(11);
  int errors = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Bytes mutated = stream;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) mutated[rng() % mutated.size()] ^= 1u << (rng() % 8);
    IgtlInputParser parser(4096);
    auto got = parser.feed(mutated.data(), mutated.size());
    if (!got.ok()) {
      ++errors;
      EXPECT_FALSE(got.error().empty());
    } else {
      EXPECT_LE(got->size(), types.size());
    }
  }
  // A flipped bit in a body breaks its CRC; in a header its version, type, size or CRC field.
  // Only flips in fields nobody checks (device name, timestamp) or that still give a valid
  // header pass, so most streams must fail.
  EXPECT_GT(errors, 1000);
}
}  // namespace
}  // namespace tofnav::net
