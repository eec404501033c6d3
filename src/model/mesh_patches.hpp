#pragma once
// The patches of a triangle mesh: faces joined across manifold edges (shared by exactly two
// faces), each patch wound consistently from its first face. Vertices closer than a tolerance
// are welded first (a soup of triangles, an STL with per-facet vertices), for the topology
// only: the mesh itself is not changed.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace tofnav::model {

struct MeshPatches {
  std::vector<int> patch_of_face;
  /// Per face: 1 when its winding is the reverse of its patch's first face's (per the edges).
  std::vector<std::uint8_t> flipped;
  std::vector<std::vector<int>> faces;  ///< per patch, its faces
  /// Per patch: every edge shared by exactly two faces wound oppositely: a closed surface.
  std::vector<std::uint8_t> closed;
};

/// `faces` must index `vertices` and be non-degenerate; `weld_tolerance` in the mesh's unit.
MeshPatches find_patches(const std::vector<Eigen::Vector3f>& vertices,
                         const std::vector<std::array<std::int32_t, 3>>& faces,
                         double weld_tolerance);

}  // namespace tofnav::model
