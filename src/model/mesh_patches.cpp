#include "model/mesh_patches.hpp"

#include <cmath>
#include <deque>
#include <unordered_map>

namespace tofnav::model {
namespace {

/// Per vertex, the index of the first vertex in the same cell of size `tolerance`.
std::vector<std::int32_t> weld(const std::vector<Eigen::Vector3f>& vertices, double tolerance) {
  std::unordered_map<std::uint64_t, std::int32_t> first;
  first.reserve(vertices.size());
  std::vector<std::int32_t> canonical(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    std::uint64_t key = 1469598103934665603ull;  // FNV-1a over the three cell indices
    for (int k = 0; k < 3; ++k) {
      const double cell = std::floor(double(vertices[i][k]) / tolerance);
      key = (key ^ static_cast<std::uint64_t>(static_cast<std::int64_t>(cell))) * 1099511628211ull;
    }
    canonical[i] = first.try_emplace(key, static_cast<std::int32_t>(i)).first->second;
  }
  return canonical;
}

struct EdgeUse {
  int face = -1;
  bool forward = false;  ///< the face runs the edge from its smaller to its larger vertex
};

using EdgeMap = std::unordered_map<std::uint64_t, std::vector<EdgeUse>>;

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}

EdgeMap edges_of(const std::vector<std::array<std::int32_t, 3>>& faces,
                 const std::vector<std::int32_t>& canonical) {
  EdgeMap edges;
  edges.reserve(faces.size() * 2);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = canonical[faces[f][k]], b = canonical[faces[f][(k + 1) % 3]];
      if (a == b) continue;
      edges[edge_key(a, b)].push_back({static_cast<int>(f), a < b});
    }
  }
  return edges;
}

}  // namespace

MeshPatches find_patches(const std::vector<Eigen::Vector3f>& vertices,
                         const std::vector<std::array<std::int32_t, 3>>& faces,
                         double weld_tolerance) {
  const std::vector<std::int32_t> canonical = weld(vertices, weld_tolerance);
  const EdgeMap edges = edges_of(faces, canonical);
  MeshPatches out;
  out.patch_of_face.assign(faces.size(), -1);
  out.flipped.assign(faces.size(), 0);
  for (std::size_t seed = 0; seed < faces.size(); ++seed) {
    if (out.patch_of_face[seed] >= 0) continue;
    const int patch = static_cast<int>(out.faces.size());
    out.faces.emplace_back();
    bool closed = true;
    std::deque<int> queue{static_cast<int>(seed)};
    out.patch_of_face[seed] = patch;
    while (!queue.empty()) {
      const int f = queue.front();
      queue.pop_front();
      out.faces[patch].push_back(f);
      for (int k = 0; k < 3; ++k) {
        const std::int32_t a = canonical[faces[f][k]], b = canonical[faces[f][(k + 1) % 3]];
        if (a == b) {  // an edge shorter than the weld tolerance: no neighbour across it
          closed = false;
          continue;
        }
        const std::vector<EdgeUse>& uses = edges.at(edge_key(a, b));
        if (uses.size() != 2) {
          closed = false;
          continue;
        }
        const EdgeUse& mine = uses[0].face == f ? uses[0] : uses[1];
        const EdgeUse& other = uses[0].face == f ? uses[1] : uses[0];
        // Consistent neighbours run a shared edge in opposite directions.
        const std::uint8_t want = out.flipped[f] ^ (mine.forward == other.forward ? 1 : 0);
        if (other.face == f) {
          closed = false;
        } else if (out.patch_of_face[other.face] < 0) {
          out.patch_of_face[other.face] = patch;
          out.flipped[other.face] = want;
          queue.push_back(other.face);
        } else if (out.flipped[other.face] != want) {
          closed = false;  // not orientable (a Moebius band) or a pinched seam
        }
      }
    }
    out.closed.push_back(closed ? 1 : 0);
  }
  return out;
}

}  // namespace tofnav::model
