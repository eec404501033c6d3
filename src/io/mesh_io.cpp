// File access and dispatch by extension; the formats live in ply_*.cpp, stl_reader.cpp,
// vtk_reader.cpp and pcd_reader.cpp.
#include "io/mesh_io.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <memory>

#include "core/huge_pages.hpp"

namespace tofnav::io {

namespace {

/// The size of a mesh file that may be read, or why not.
Result<std::size_t> readable_size(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return fail(name + ": no such file");
  if (!std::filesystem::is_regular_file(status)) return fail(name + ": not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return fail(name + ": cannot read its size (" + ec.message() + ")");
  if (size > kMaxMeshFileBytes)
    return fail(name + ": " + std::to_string(size) + " bytes, larger than the " +
                std::to_string(kMaxMeshFileBytes >> 20) + " MiB a mesh file may be");
  return static_cast<std::size_t>(size);
}

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

Result<File> open_for_reading(const std::filesystem::path& path) {
  File file(std::fopen(path.string().c_str(), "rb"), &std::fclose);
  if (!file) return fail(path.string() + ": cannot open for reading");
  return file;
}

/// The whole file in huge-page memory (a scan is megabytes: core/huge_pages.hpp); a file
/// that changed size while it was read is an error.
Result<HugeBytes> read_file_huge(const std::filesystem::path& path) {
  auto size = readable_size(path);
  if (!size) return size.take_error();
  auto file = open_for_reading(path);
  if (!file) return file.take_error();
  HugeBytes bytes(*size);
  if (bytes.data() == nullptr) return fail(path.string() + ": out of memory");
  const std::size_t n = std::fread(bytes.data(), 1, *size, file->get());
  if (std::ferror(file->get())) return fail(path.string() + ": read error");
  if (n != *size || std::fgetc(file->get()) != EOF)
    return fail(path.string() + ": the file changed while it was read");
  return bytes;
}

template <class T, class Parse>
Result<T> read_with(const std::filesystem::path& path, Parse parse) {
  auto bytes = read_file_huge(path);
  if (!bytes) return bytes.take_error();
  return parse(bytes->view(), path.string());
}

}  // namespace

Result<std::string> read_file_bytes(const std::filesystem::path& path) {
  auto size = readable_size(path);
  if (!size) return size.take_error();
  auto file = open_for_reading(path);
  if (!file) return file.take_error();
  std::string bytes;
  bytes.reserve(*size);
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file->get())) > 0) bytes.append(buffer, n);
  if (std::ferror(file->get())) return fail(path.string() + ": read error");
  return bytes;
}

Result<geometry::Mesh> read_ply(const std::filesystem::path& path) {
  return read_with<geometry::Mesh>(path, parse_ply);
}
Result<geometry::Mesh> read_stl(const std::filesystem::path& path) {
  return read_with<geometry::Mesh>(path, parse_stl);
}
Result<geometry::Mesh> read_vtk(const std::filesystem::path& path) {
  return read_with<geometry::Mesh>(path, parse_vtk);
}
Result<PcdCloud> read_pcd_cloud(const std::filesystem::path& path) {
  return read_with<PcdCloud>(path, parse_pcd);
}
Result<geometry::Mesh> read_pcd(const std::filesystem::path& path) {
  auto cloud = read_pcd_cloud(path);
  if (!cloud) return cloud.take_error();
  return std::move(cloud->mesh);
}

Result<geometry::Mesh> read_mesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") return read_ply(path);
  if (ext == ".stl") return read_stl(path);
  if (ext == ".vtk") return read_vtk(path);
  if (ext == ".pcd") return read_pcd(path);
  return fail(path.string() + ": unknown mesh format '" + ext +
              "' (expected .ply, .stl, .vtk or .pcd)");
}

}  // namespace tofnav::io
