#include "model/orientation.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "model/mesh_patches.hpp"
#include "model/triangle_bvh.hpp"

namespace tofnav::model {
namespace {

using Eigen::Vector3d;

/// A face as its patch winds it: centroid, unit normal, area.
struct OrientedFace {
  Vector3d centroid, normal;
  double area = 0;
};

OrientedFace oriented_face(const geometry::Mesh& mesh, int f, bool flipped) {
  const auto& face = mesh.faces[f];
  const Vector3d a = mesh.vertices[face[0]].cast<double>();
  const Vector3d b = mesh.vertices[face[1]].cast<double>();
  const Vector3d c = mesh.vertices[face[2]].cast<double>();
  const Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  return {(a + b + c) / 3.0, (flipped ? -n : n) / len, 0.5 * len};
}

/// Up to `n` faces of the patch, spread evenly over its cumulative area.
std::vector<int> sample_faces(const geometry::Mesh& mesh, const std::vector<int>& faces, int n) {
  if (static_cast<int>(faces.size()) <= n) return faces;
  std::vector<double> cumulative;
  cumulative.reserve(faces.size());
  double total = 0;
  for (int f : faces) cumulative.push_back(total += oriented_face(mesh, f, false).area);
  std::vector<int> out;
  for (int i = 0; i < n; ++i) {
    const double at = (i + 0.5) / n * total;
    const auto k = std::lower_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin();
    out.push_back(faces[std::min<std::size_t>(k, faces.size() - 1)]);
  }
  return out;
}

Vector3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector3d d;
  do d = {g(rng), g(rng), g(rng)};
  while (!(d.norm() > 1e-9));
  return d.normalized();
}

Vector3d random_in_hemisphere(std::mt19937_64& rng, const Vector3d& n) {
  const Vector3d d = random_direction(rng);
  return d.dot(n) < 0 ? -d : d;
}

struct Context {
  const geometry::Mesh& mesh;
  const MeshPatches& patches;
  const TriangleBvh& bvh;
  const OrientationParams& params;
  double offset = 0;
  std::mt19937_64 rng;
};

/// Closed patch: area-weighted vote, > 0 when the patch's winding points outward (ray parity).
double parity_vote(Context& c, const std::vector<int>& faces, double& total_area) {
  double vote = 0;
  total_area = 0;
  for (int f : sample_faces(c.mesh, faces, c.params.samples_per_patch)) {
    const OrientedFace o = oriented_face(c.mesh, f, c.patches.flipped[f] != 0);
    const Vector3d front = o.centroid + c.offset * o.normal;
    int odd = 0;
    for (int r = 0; r < c.params.parity_rays; ++r) {
      odd += c.bvh.crossings(front, random_direction(c.rng)) % 2;
    }
    const bool inside = 2 * odd > c.params.parity_rays;
    vote += inside ? -o.area : o.area;
    total_area += o.area;
  }
  return vote;
}

/// Open patch: the area-weighted shares of rays that escape from its front and its back.
std::pair<double, double> visibility_vote(Context& c, const std::vector<int>& faces) {
  double front = 0, back = 0;
  for (int f : sample_faces(c.mesh, faces, c.params.samples_per_patch)) {
    const OrientedFace o = oriented_face(c.mesh, f, c.patches.flipped[f] != 0);
    int out_front = 0, out_back = 0;
    for (int r = 0; r < c.params.visibility_rays; ++r) {
      const Vector3d d = random_in_hemisphere(c.rng, o.normal);
      out_front += c.bvh.escapes(o.centroid + c.offset * o.normal, d);
      out_back += c.bvh.escapes(o.centroid - c.offset * o.normal, -d);
    }
    front += o.area * out_front / c.params.visibility_rays;
    back += o.area * out_back / c.params.visibility_rays;
  }
  return {front, back};
}

/// Signed volume enclosed by the faces as their patch winds them (divergence theorem).
double patch_volume(const geometry::Mesh& mesh, const std::vector<int>& faces,
                    const MeshPatches& patches) {
  double v = 0;
  for (int f : faces) {
    const auto& face = mesh.faces[f];
    const Vector3d a = mesh.vertices[face[0]].cast<double>();
    const Vector3d b = mesh.vertices[face[1]].cast<double>();
    const Vector3d cc = mesh.vertices[face[2]].cast<double>();
    const double six_v = a.dot(b.cross(cc));
    v += patches.flipped[f] ? -six_v : six_v;
  }
  return v / 6.0;
}

/// Whether the patch, as wound from its first face, must be reversed as a whole.
bool reverse_patch(Context& c, int patch, OrientationReport& report) {
  const std::vector<int>& faces = c.patches.faces[patch];
  if (c.patches.closed[patch]) {
    ++report.closed_patches;
    double total = 0;
    const double vote = parity_vote(c, faces, total);
    const double volume = patch_volume(c.mesh, faces, c.patches);
    bool reverse = vote < 0;
    if (std::abs(vote) <= c.params.close_vote_share * total) {
      ++report.volume_decided;
      reverse = volume < 0;
    }
    report.closed_volume += reverse ? -volume : volume;
    return reverse;
  }
  ++report.open_patches;
  const auto [front, back] = visibility_vote(c, faces);
  if (std::abs(front - back) <= c.params.ambiguous_share * (front + back)) {
    ++report.ambiguous_patches;
    std::size_t against_file = 0;  // keep the file's majority winding
    for (int f : faces) against_file += c.patches.flipped[f];
    return 2 * against_file > faces.size();
  }
  return back > front;
}

}  // namespace

OrientationReport orient_outward(geometry::Mesh& mesh, const OrientationParams& params) {
  OrientationReport report;
  report.faces = mesh.faces.size();
  if (mesh.faces.empty()) return report;
  Eigen::AlignedBox3d box;
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) box.extend(mesh.vertices[f[k]].cast<double>());
  const double diagonal = box.diagonal().norm();
  const MeshPatches patches =
      find_patches(mesh.vertices, mesh.faces, std::max(diagonal * params.weld_frac, 1e-12));
  const TriangleBvh bvh(mesh.vertices, mesh.faces);
  Context c{
      mesh, patches, bvh, params, diagonal * params.offset_frac, std::mt19937_64(params.seed)};
  std::vector<std::uint8_t> reverse(mesh.faces.size(), 0);
  for (std::size_t p = 0; p < patches.faces.size(); ++p) {
    const bool whole = reverse_patch(c, static_cast<int>(p), report);
    for (int f : patches.faces[p]) reverse[f] = patches.flipped[f] ^ (whole ? 1 : 0);
  }
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if (!reverse[f]) continue;
    auto& face = mesh.faces[f];
    std::swap(face[1], face[2]);
    // A reversed face starts at its smallest index: a mesh whose faces do and that was
    // reversed in any way comes back with the same faces (the model's samples depend on it).
    std::rotate(face.begin(), std::min_element(face.begin(), face.end()), face.end());
    ++report.reversed;
  }
  return report;
}

}  // namespace tofnav::model
