#pragma once
// Reading and writing meshes and point clouds: PLY (read and write: ascii, binary little- and
// big-endian), STL (ascii, binary), legacy VTK ASCII POLYDATA (also the 5.1 cell layout), PCD
// (ascii, binary, binary_compressed / LZF).
// Every reader validates its input and returns an Error naming the file, the line or byte
// offset, and the problem; none crashes on a truncated or hostile file.
//
// What the readers keep (the same policy for every format):
// - Values as stored: no unit conversion, no normalisation of normals (the UWA PLY normals are
//   not unit length and stay so), no transform applied (PCD VIEWPOINT is reported in PcdInfo).
// - Non-finite coordinates (NaN, inf) are kept in place and never dropped: in organised PCD
//   clouds a point's index is its pixel. Callers that need finite points filter them;
//   `summarize` (mesh_summary.hpp) counts them.
// - Polygons are triangulated as fans (v0, vi, vi+1); VTK triangle strips are triangulated
//   keeping their winding. A face with fewer than 3 vertices, or an index outside the vertex
//   list, is an error.
// - STL holds per-facet normals and no shared vertices: identical vertices are merged (exact
//   bit equality, -0 == +0) and the facet normals are not kept (the winding gives them).
// - Counts in a header are checked against the bytes that follow before anything is allocated.
// - PLY colours must be uchar red green blue (alpha and other properties are skipped); PCD
//   colours are rgb / rgba packed 0x00RRGGBB in a float or uint32; VTK colours come from
//   POINT_DATA COLOR_SCALARS. Trailing data after the last element is an error (PCD: except
//   the zero padding PCL writes).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.hpp"
#include "geometry/mesh.hpp"

namespace tofnav::io {

/// By extension (.ply .stl .vtk .pcd, case-insensitive).
Result<geometry::Mesh> read_mesh(const std::filesystem::path& path);

Result<geometry::Mesh> read_ply(const std::filesystem::path& path);
Result<geometry::Mesh> read_stl(const std::filesystem::path& path);
Result<geometry::Mesh> read_vtk(const std::filesystem::path& path);
/// PCD in its own unit (PCL files are in metres: scale by 1000 for mm at the caller).
Result<geometry::Mesh> read_pcd(const std::filesystem::path& path);

/// What a PCD header says beyond the points themselves.
struct PcdInfo {
  std::string version;              ///< as written ("0.7", ".5")
  std::string data;                 ///< "ascii", "binary" or "binary_compressed"
  std::vector<std::string> fields;  ///< all FIELDS, including the ones not read
  int width = 0;                    ///< WIDTH, HEIGHT as in the header (also when HEIGHT=1)
  int height = 0;
  /// VIEWPOINT tx ty tz qw qx qy qz: the sensor pose PCL stores beside the cloud. Not applied
  /// to the points (PCL does not apply it either); see is_identity_viewpoint().
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
  bool is_identity_viewpoint() const {
    return viewpoint == std::array<double, 7>{0, 0, 0, 1, 0, 0, 0};
  }
};
struct PcdCloud {
  geometry::Mesh mesh;
  PcdInfo info;
};
Result<PcdCloud> read_pcd_cloud(const std::filesystem::path& path);

/// The parsers behind read_*, on a file's bytes in memory; `name` appears in error messages.
Result<geometry::Mesh> parse_ply(std::string_view bytes, std::string_view name);
Result<geometry::Mesh> parse_stl(std::string_view bytes, std::string_view name);
Result<geometry::Mesh> parse_vtk(std::string_view bytes, std::string_view name);
Result<PcdCloud> parse_pcd(std::string_view bytes, std::string_view name);

/// The whole file, or an error naming it.
/// Mesh and cloud files above this size are refused unread (bytes): 1 GiB, ten times the
/// largest scan in data/.
constexpr std::uintmax_t kMaxMeshFileBytes = std::uintmax_t{1} << 30;

Result<std::string> read_file_bytes(const std::filesystem::path& path);

enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };
/// Vertices (float x y z), normals (float nx ny nz) and colours (uchar red green blue) when the
/// mesh has them, faces as `list uchar int vertex_indices`. ASCII floats are written in the
/// shortest form that reads back to the same float, so both formats round-trip exactly.
/// Fails on an inconsistent mesh (normals/colours not one per vertex, index out of range).
Status write_ply(const std::filesystem::path& path, const geometry::Mesh& mesh,
                 PlyFormat format = PlyFormat::binary_little_endian);
/// The bytes write_ply writes.
Result<std::string> format_ply(const geometry::Mesh& mesh,
                               PlyFormat format = PlyFormat::binary_little_endian);

}  // namespace tofnav::io
