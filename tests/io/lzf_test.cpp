#include "io/lzf.hpp"

#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lzf_literal.hpp"

namespace tofnav::io::detail {
namespace {

using ::testing::HasSubstr;

std::string bytes(std::initializer_list<int> v) {
  std::string s;
  for (const int b : v) s += static_cast<char>(b);
  return s;
}

TEST(Lzf, LiteralRunsRoundTrip) {
  std::mt19937 rng(5);
  std::string plain(1000, '\0');
  for (char& c : plain) c = static_cast<char>(rng());
  std::string out;
  EXPECT_FALSE(lzf_decompress(test::lzf_literal(plain), out, plain.size()));
  EXPECT_EQ(out, plain);
}

TEST(Lzf, BackReferencesShortLongAndOverlapping) {
  // "ab", then a reference of length 3 at distance 2 (overlapping: "aba"), then a long reference
  // (len field 7 + 10 extra = 17, + 2 = 19) at distance 1 repeating the last byte.
  const std::string in = bytes({0x01, 'a', 'b', (1 << 5) | 0, 0x01, (7 << 5) | 0, 10, 0x00});
  std::string out;
  const auto err = lzf_decompress(in, out, 2 + 3 + 19);
  ASSERT_FALSE(err) << err->problem;
  EXPECT_EQ(out, "ababa" + std::string(19, 'a'));
}

TEST(Lzf, CorruptStreamsAreErrorsNotOverruns) {
  std::string out;
  // Reference before the start of the output.
  auto e = lzf_decompress(bytes({0x00, 'a', (1 << 5), 0x05}), out, 4);
  ASSERT_TRUE(e);
  EXPECT_THAT(e->problem, HasSubstr("before the start"));
  // Literal longer than the input.
  e = lzf_decompress(bytes({0x05, 'a', 'b'}), out, 6);
  ASSERT_TRUE(e);
  EXPECT_THAT(e->problem, HasSubstr("past the end of the data"));
  // Output larger than declared.
  e = lzf_decompress(bytes({0x02, 'a', 'b', 'c'}), out, 2);
  ASSERT_TRUE(e);
  EXPECT_THAT(e->problem, HasSubstr("declared size"));
  e = lzf_decompress(bytes({0x00, 'a', (7 << 5), 200, 0x00}), out, 10);
  ASSERT_TRUE(e);
  EXPECT_THAT(e->problem, HasSubstr("past the declared size"));
  // Output shorter than declared; cut-off references.
  e = lzf_decompress(bytes({0x00, 'a'}), out, 2);
  ASSERT_TRUE(e);
  EXPECT_THAT(e->problem, HasSubstr("1 of 2 bytes"));
  EXPECT_TRUE(lzf_decompress(bytes({0x00, 'a', (7 << 5)}), out, 10));
  EXPECT_TRUE(lzf_decompress(bytes({0x00, 'a', (1 << 5)}), out, 10));
}

TEST(Lzf, RandomStreamsNeverOverrun) {
  std::mt19937 rng(11);
  std::string out;
  int decoded = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string in(rng() % 64, '\0');
    for (char& c : in) c = static_cast<char>(rng());
    const std::size_t size = rng() % 300;
    if (!lzf_decompress(in, out, size)) ++decoded;
    EXPECT_EQ(out.size(), size);
  }
  RecordProperty("decoded", decoded);
}

TEST(Lzf, MaxOutputBoundsEveryStream) {
  // The densest stream: a literal then long references of 264 bytes each, 3 bytes apiece.
  std::string in = bytes({0x00, 'x'});
  for (int i = 0; i < 100; ++i) in += bytes({(7 << 5), 255, 0x00});
  std::string out;
  ASSERT_FALSE(lzf_decompress(in, out, 1 + 100 * 264));
  EXPECT_GE(lzf_max_output(in.size()), out.size());
}

}  // namespace
}  // namespace tofnav::io::detail
