// Fuzz-style tests: truncated and bit-flipped copies of real (or real-derived) files of every
// format must give an error or a valid mesh, never a crash, an out-of-bounds access (run under
// ASan+UBSan) or an inconsistent result. Inputs are kept small so the suite stays fast.
#include <algorithm>
#include <bit>
#include <cstdlib>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/mesh_io.hpp"
#include "lzf_literal.hpp"
#include "stl_samples.hpp"
#include "support/data.hpp"

namespace tofnav::io {
namespace {

using geometry::Mesh;
using Parser = std::function<Result<Mesh>(std::string_view, std::string_view)>;

struct Sample {
  std::string label;
  std::string bytes;
  Parser parse;
  bool binary = false;  ///< every truncation before the padding must fail
};

Result<Mesh> parse_pcd_mesh(std::string_view bytes, std::string_view name) {
  auto c = parse_pcd(bytes, name);
  if (!c) return c.take_error();
  return std::move(c->mesh);
}

// A valid mesh whatever the input: the invariants every caller relies on.
void expect_consistent(const Mesh& m, const std::string& what) {
  const std::size_t n = m.vertices.size();
  ASSERT_TRUE(m.normals.empty() || m.normals.size() == n) << what;
  ASSERT_TRUE(m.colors.empty() || m.colors.size() == n) << what;
  for (const auto& f : m.faces)
    for (const int i : f) ASSERT_TRUE(i >= 0 && static_cast<std::size_t>(i) < n) << what;
  if (m.organized_height > 0) {
    ASSERT_EQ(static_cast<std::size_t>(m.organized_width) * m.organized_height, n) << what;
  }
}

void expect_error_names_file(const Result<Mesh>& r, const std::string& what) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().rfind("fuzz: ", 0), 0u) << what << ": " << r.error();
}

// Bytes up to the last one that matters (trailing whitespace and zero padding can go).
std::size_t meaningful_size(const std::string& s) {
  std::size_t n = s.size();
  while (n > 0 && (s[n - 1] == '\0' || s[n - 1] == '\n' || s[n - 1] == ' ' || s[n - 1] == '\r'))
    --n;
  return n;
}

void fuzz(const Sample& sample) {
  SCOPED_TRACE(sample.label);
  const std::string& s = sample.bytes;
  auto whole = sample.parse(s, "fuzz");
  ASSERT_TRUE(whole.ok()) << whole.error();
  expect_consistent(*whole, "whole");

  // Truncation: every cut inside the first 400 bytes (the header), then 300 spread over the rest.
  std::vector<std::size_t> cuts;
  for (std::size_t c = 0; c < std::min<std::size_t>(400, s.size()); ++c) cuts.push_back(c);
  for (int k = 0; k < 300; ++k)
    cuts.push_back(400 + (s.size() - std::min<std::size_t>(400, s.size())) * k / 300);
  const std::size_t needed = meaningful_size(s);
  int errors = 0;
  for (const std::size_t cut : cuts) {
    if (cut >= s.size()) continue;
    const std::string what = "cut at " + std::to_string(cut);
    auto r = sample.parse(std::string_view(s).substr(0, cut), "fuzz");
    if (r.ok()) {
      expect_consistent(*r, what);
      if (sample.binary && cut < needed) ADD_FAILURE() << what << " of a binary file was accepted";
    } else {
      expect_error_names_file(r, what);
      ++errors;
    }
  }
  EXPECT_GT(errors, static_cast<int>(cuts.size() * 9 / 10)) << "most truncations must fail";

  // Bit flips: 1-3 flipped bits, in the first 512 bytes half of the time (longer runs: the
  // libFuzzer harnesses of fuzz/, `make fuzz`).
  const int rounds = 400;
  std::mt19937 rng(12345);
  int accepted = 0;
  for (int seed = 0; seed < rounds; ++seed) {
    std::string t = s;
    const int flips = 1 + static_cast<int>(rng() % 3);
    const std::size_t range = (seed % 2 == 0) ? std::min<std::size_t>(512, t.size()) : t.size();
    std::string what = "flips";
    for (int f = 0; f < flips; ++f) {
      const std::size_t at = rng() % range;
      const int bit = static_cast<int>(rng() % 8);
      t[at] = static_cast<char>(t[at] ^ (1 << bit));
      what += " " + std::to_string(at) + ":" + std::to_string(bit);
    }
    auto r = sample.parse(t, "fuzz");
    if (r.ok()) {
      expect_consistent(*r, what);
      ++accepted;
    } else {
      expect_error_names_file(r, what);
    }
  }
  ::testing::Test::RecordProperty(sample.label + " accepted flips", accepted);
}

// The first `n` vertices of a real mesh and the faces among them.
Mesh real_subset(const std::string& rel, std::size_t n) {
  auto full = read_mesh(test::data_file(rel));
  EXPECT_TRUE(full.ok()) << full.error();
  Mesh m;
  if (!full) return m;
  n = std::min(n, full->vertices.size());
  m.vertices.assign(full->vertices.begin(),
                    full->vertices.begin() + static_cast<std::ptrdiff_t>(n));
  if (full->has_normals())
    m.normals.assign(full->normals.begin(), full->normals.begin() + static_cast<std::ptrdiff_t>(n));
  for (const auto& f : full->faces)
    if (static_cast<std::size_t>(std::max({f[0], f[1], f[2]})) < n) m.faces.push_back(f);
  return m;
}

TEST(Fuzz, Ply) {
  Mesh m = real_subset("uwa-parasaurolophus-model/parasaurolophus_6700.ply", 150);
  ASSERT_GT(m.faces.size(), 20u);
  m.colors.assign(m.vertices.size(), {10, 200, 30});
  fuzz({"ply ascii", *format_ply(m, PlyFormat::ascii), parse_ply});
  fuzz({"ply binary le", *format_ply(m, PlyFormat::binary_little_endian), parse_ply, true});
  // Scalars and lists of every type, an extra element, big-endian.
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement vertex 40\nproperty double z\n"
      "property list uint short extra\nproperty float y\nproperty int x\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nelement edge 3\nproperty char a\n"
      "property ushort b\nelement face 10\nproperty list ushort uint vertex_index\n"
      "property double q\nend_header\n";
  std::mt19937 rng(3);
  const auto be = [&s](const void* p, std::size_t n) {
    for (std::size_t k = n; k-- > 0;) s += static_cast<const char*>(p)[k];
  };
  for (int i = 0; i < 40; ++i) {
    const double z = i * 0.25;
    const std::uint32_t extra = static_cast<std::uint32_t>(i % 3);
    const float y = -1.5f * static_cast<float>(i);
    const std::int32_t x = i;
    be(&z, 8), be(&extra, 4);
    for (std::uint32_t k = 0; k < extra; ++k) s += "\x01\x02";
    be(&y, 4), be(&x, 4);
    s += "abc";
  }
  s += std::string(9, '\x07');
  for (int f = 0; f < 10; ++f) {
    const std::uint16_t count = static_cast<std::uint16_t>(3 + f % 3);
    be(&count, 2);
    for (int k = 0; k < count; ++k) {
      const std::uint32_t idx = rng() % 40;
      be(&idx, 4);
    }
    const double q = f;
    be(&q, 8);
  }
  fuzz({"ply binary be, all types", s, parse_ply, true});
}

TEST(Fuzz, Pcd) {
  const auto read = [](const char* rel) {
    auto bytes = read_file_bytes(test::data_file(rel));
    EXPECT_TRUE(bytes.ok());
    return bytes.ok() ? *bytes : std::string();
  };
  fuzz({"bun4.pcd (ascii, v.5 header)", read("pcl-milk-recognition/bun4.pcd"), parse_pcd_mesh});
  // The real LZF stream: literal runs and back-references as PCL writes them.
  fuzz({"milk.pcd (binary_compressed)", read("pcl-milk-recognition/milk.pcd"), parse_pcd_mesh,
        true});
  // Binary, organised, with colour, normals, NaN and a skipped multi-count field.
  std::string header =
      "VERSION 0.7\nFIELDS x y z rgb normal_x normal_y normal_z extra\nSIZE 4 4 4 4 4 4 4 2\n"
      "TYPE F F F F F F F U\nCOUNT 1 1 1 1 1 1 1 3\nWIDTH 8\nHEIGHT 6\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 48\nDATA ";
  std::string aos;
  for (int i = 0; i < 48; ++i) {
    const float v[7] = {i % 5 == 0 ? std::numeric_limits<float>::quiet_NaN() : 0.01f * i,
                        0.5f,
                        1.0f + i,
                        std::bit_cast<float>(0x00102030u),
                        0,
                        0,
                        1};
    aos.append(reinterpret_cast<const char*>(v), sizeof v);
    aos.append(6, '\x05');
  }
  fuzz({"binary organised", header + "binary\n" + aos, parse_pcd_mesh, true});
  std::string soa;
  const std::size_t sizes[] = {4, 4, 4, 4, 4, 4, 4, 6};
  std::size_t offset = 0;
  for (const std::size_t size : sizes) {
    for (int i = 0; i < 48; ++i) soa += aos.substr(static_cast<std::size_t>(i) * 34 + offset, size);
    offset += size;
  }
  const std::string packed = test::lzf_literal(soa);
  std::string compressed = header + "binary_compressed\n";
  const auto u32 = [&compressed](std::size_t v) {
    const auto w = static_cast<std::uint32_t>(v);
    compressed.append(reinterpret_cast<const char*>(&w), 4);
  };
  u32(packed.size());
  u32(soa.size());
  fuzz({"binary_compressed organised", compressed + packed, parse_pcd_mesh, true});
}

TEST(Fuzz, Vtk) {
  const Mesh m = real_subset("pelvis-atlas-jhu/sacrum/Sacrum2_cpd.vtk", 120);
  ASSERT_GT(m.faces.size(), 20u);
  std::ostringstream s;
  s.precision(9);
  s << "# vtk DataFile Version 4.0\nvtk output\nASCII\nDATASET POLYDATA\n"
    << "FIELD FieldData 1\nTIME 1 1 double\n0\nPOINTS " << m.vertices.size() << " float\n";
  for (const auto& v : m.vertices) s << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  s << "LINES 2 7\n2 0 1\n3 1 2 3\nPOLYGONS " << m.faces.size() << ' ' << 4 * m.faces.size()
    << '\n';
  for (const auto& f : m.faces) s << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  s << "TRIANGLE_STRIPS 1 6\n5 4 5 6 7 8\nPOINT_DATA " << m.vertices.size()
    << "\nSCALARS s float 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < m.vertices.size(); ++i) s << i << ' ';
  s << "\nNORMALS normals float\n";
  for (std::size_t i = 0; i < m.vertices.size(); ++i) s << "0 0 1\n";
  fuzz({"vtk from the sacrum", s.str(), parse_vtk});
}

TEST(Fuzz, Stl) {
  auto tris = test::cube_triangles(12.5f);
  const auto more = test::cube_triangles(3.0f);
  tris.insert(tris.end(), more.begin(), more.end());
  fuzz({"stl binary", test::binary_stl(tris, "solid but binary"), parse_stl, true});
  fuzz({"stl ascii", test::ascii_stl(tris), parse_stl});
}

}  // namespace
}  // namespace tofnav::io
