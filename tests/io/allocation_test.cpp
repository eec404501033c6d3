// Issue 21: readers size their allocations by what the file can hold, never by a header's
// count alone. The largest single allocation of a parse is measured by replacing the global
// operator new in this test binary.

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/mesh_io.hpp"
#include "support/data.hpp"

namespace {
std::atomic<std::size_t> g_largest{0};
void* counted(std::size_t n) {
  std::size_t seen = g_largest.load();
  while (n > seen && !g_largest.compare_exchange_weak(seen, n)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) {
  return counted(n);
}
void* operator new[](std::size_t n) {
  return counted(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace tofnav::io {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// One face record takes 1 byte (a uchar count of 0) but a face 12: reserving by the header's
// count took 12 bytes per byte of file.
TEST(Allocation, APlyFaceCountReservesNoMoreThanTheFileCanHold) {
  const std::size_t faces = 4u << 20;
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
      "y\nproperty float z\nelement face " +
      std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
  ply.append(36, '\0');     // three vertices
  ply.append(faces, '\3');  // every face claims 3 indices, none follows
  g_largest = 0;
  const auto r = parse_ply(ply, "f.ply");
  const std::size_t largest = g_largest.load();
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("f.ply"));
  // The faces the data can hold: 13 bytes each (a count and three int32).
  EXPECT_LE(largest, ply.size() / 13 * 12 + 4096)
      << largest << " bytes for a " << ply.size() << "-byte file";
}

TEST(Allocation, AMeshFileAboveTheSizeLimitIsRefusedUnread) {
  const fs::path dir = tofnav::test::scratch_dir("allocation");
  const fs::path big = dir / "big.stl";
  std::FILE* f = std::fopen(big.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(ftruncate(fileno(f), static_cast<off_t>(kMaxMeshFileBytes) + 1), 0);  // sparse
  std::fclose(f);
  g_largest = 0;
  const auto r = read_mesh(big);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("big.stl"));
  EXPECT_THAT(r.error(), HasSubstr("larger than the"));
  EXPECT_LT(g_largest.load(), std::size_t{1} << 20);
}

}  // namespace
}  // namespace tofnav::io
