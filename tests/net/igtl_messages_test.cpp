// The packed messages read back by libopenigtlink (version 1) and, for header version 2, the
// extended-header layout of the OpenIGTLink 3 specification around the same content.

#include <gtest/gtest.h>

#include <igtlMessageHeader.h>
#include <igtlStringMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_util.h>

#include <cstring>

#include "net/igtl_messages.hpp"

namespace tofnav::net {
namespace {

std::uint64_t be_at(const IgtlBytes& b, std::size_t offset, int width) {
  std::uint64_t v = 0;
  for (int i = 0; i < width; ++i) v = (v << 8) | b[offset + i];
  return v;
}

/// Unpacks version-1 bytes with the library into `message`; the library checks the CRC.
void unpack_v1(const IgtlBytes& bytes, igtl::MessageBase* message) {
  igtl::MessageHeader::Pointer header = igtl::MessageHeader::New();
  header->InitPack();
  std::memcpy(header->GetPackPointer(), bytes.data(), header->GetPackSize());
  header->Unpack();
  message->SetMessageHeader(header);
  message->AllocatePack();
  ASSERT_EQ(static_cast<std::size_t>(message->GetPackBodySize()), bytes.size() - 58);
  std::memcpy(message->GetPackBodyPointer(), bytes.data() + 58, bytes.size() - 58);
  ASSERT_TRUE(message->Unpack(1) & igtl::MessageHeader::UNPACK_BODY) << "CRC or body rejected";
}

Eigen::Isometry3d a_pose() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(12.5, -340.25, 1234.75);
  return pose;
}

TEST(IgtlMessages, AVersion1TransformReadsBackWithTheLibrary) {
  const IgtlTransform transform{"ImpactorToReference", a_pose()};
  const IgtlBytes bytes = pack_igtl_transform(transform, 1766548800.25, 1);
  EXPECT_EQ(be_at(bytes, 0, 2), 1u);
  igtl::TransformMessage::Pointer message = igtl::TransformMessage::New();
  unpack_v1(bytes, message.GetPointer());
  EXPECT_STREQ(message->GetDeviceName(), "ImpactorToReference");
  EXPECT_STREQ(message->GetDeviceType(), "TRANSFORM");
  igtl::Matrix4x4 m;
  message->GetMatrix(m);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(m[r][c], static_cast<float>(transform.pose.matrix()(r, c))) << r << "," << c;
    }
  }
  igtl::TimeStamp::Pointer stamp = igtl::TimeStamp::New();
  message->GetTimeStamp(stamp);
  EXPECT_NEAR(stamp->GetTimeStamp(), 1766548800.25, 1e-6);
}

TEST(IgtlMessages, Version2IsTheVersion1ContentBehindAnExtendedHeaderWithEmptyMetadata) {
  const IgtlBytes v1 = pack_igtl_string("CupAngles", "{\"x\": 1}", 100.5, 1);
  const IgtlBytes v2 = pack_igtl_string("CupAngles", "{\"x\": 1}", 100.5, 2);
  const std::size_t content = v1.size() - 58;
  ASSERT_EQ(v2.size(), 58 + 12 + content + 2);
  EXPECT_EQ(be_at(v2, 0, 2), 2u);                               // header version
  EXPECT_EQ(0, std::memcmp(v1.data() + 2, v2.data() + 2, 40));  // type, name, timestamp
  EXPECT_EQ(be_at(v2, 42, 8), 12 + content + 2);                // body size
  IgtlBytes body(v2.begin() + 58, v2.end());
  EXPECT_EQ(be_at(v2, 50, 8), crc64(body.data(), body.size(), crc64(nullptr, 0, 0)));
  EXPECT_EQ(be_at(v2, 58, 2), 12u);  // EXT_HEADER_SIZE
  EXPECT_EQ(be_at(v2, 60, 2), 2u);   // METADATA_HEADER_SIZE: the index count alone
  EXPECT_EQ(be_at(v2, 62, 4), 0u);   // METADATA_SIZE
  EXPECT_EQ(0, std::memcmp(v1.data() + 58, v2.data() + 70, content));
  EXPECT_EQ(be_at(v2, v2.size() - 2, 2), 0u);  // INDEX_COUNT
}

TEST(IgtlMessages, AStringIsUtf8EncodedAndReadsBackByteForByte) {
  const std::string text = "Inklination 40\xc2\xb0, \xe2\x80\x9cok\xe2\x80\x9d";
  igtl::StringMessage::Pointer message = igtl::StringMessage::New();
  unpack_v1(pack_igtl_string("Note", text, 0, 1), message.GetPointer());
  EXPECT_EQ(message->GetEncoding(), 106);
  EXPECT_EQ(std::string(message->GetString()), text);
}

TEST(IgtlMessages, AStringBeyond65535BytesIsRefusedNamingItsDevice) {
  EXPECT_NO_THROW(pack_igtl_string("Big", std::string(65535, 'a'), 0, 2));
  try {
    (void)pack_igtl_string("Big", std::string(65536, 'a'), 0, 2);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Big"), std::string::npos) << e.what();
  }
}

TEST(IgtlMessages, DeviceNamesHold20BytesLongerOnesAreCut) {
  igtl::TransformMessage::Pointer exact = igtl::TransformMessage::New();
  unpack_v1(pack_igtl_transform({"ReferenceToTrackerXY", a_pose()}, 0, 1), exact.GetPointer());
  EXPECT_EQ(std::string(exact->GetDeviceName()), "ReferenceToTrackerXY");
  igtl::TransformMessage::Pointer cut = igtl::TransformMessage::New();
  unpack_v1(pack_igtl_transform({"PointerTipToReference", a_pose()}, 0, 1), cut.GetPointer());
  EXPECT_EQ(std::string(cut->GetDeviceName()), "PointerTipToReferenc");
}

TEST(IgtlMessages, AFrameGivesItsTransformsThenItsStringsAllWithItsTimestamp) {
  IgtlFrame frame;
  frame.timestamp_s = 1766548800.125;
  frame.transforms = {{"A", a_pose()}, {"B", Eigen::Isometry3d::Identity()}};
  frame.strings = {{"S", "text"}};
  const auto packed = pack_igtl_frame(frame, 2);
  ASSERT_EQ(packed.size(), 3u);
  const std::uint64_t stamp = be_at(*packed[0], 34, 8);
  EXPECT_EQ(stamp >> 32, 1766548800u);
  for (const auto& message : packed) EXPECT_EQ(be_at(*message, 34, 8), stamp);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(packed[2]->data()) + 2), "STRING");
}

}  // namespace
}  // namespace tofnav::net
