#include "model/triangle_bvh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tofnav::model {
namespace {

using Eigen::Vector3d;

constexpr int kLeafSize = 4;
constexpr int kMaxDepth = 48;

/// Moller & Trumbore (1997): the hit distance t > 0 along dir, or a negative value.
double ray_triangle(const Vector3d& o, const Vector3d& d, const std::array<Vector3d, 3>& tri) {
  const Vector3d e1 = tri[1] - tri[0], e2 = tri[2] - tri[0];
  const Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return -1;
  const double inv = 1.0 / det;
  const Vector3d s = o - tri[0];
  const double u = s.dot(p) * inv;
  if (u < 0 || u > 1) return -1;
  const Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return -1;
  return e2.dot(q) * inv;
}

/// Slab test: does the ray (t >= 0) meet the box?
bool ray_box(const Vector3d& o, const Vector3d& inv_d, const Eigen::AlignedBox3d& box) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    double a = (box.min()[k] - o[k]) * inv_d[k], b = (box.max()[k] - o[k]) * inv_d[k];
    if (std::isnan(a) || std::isnan(b)) {  // parallel to the slab, origin on its plane
      if (o[k] < box.min()[k] || o[k] > box.max()[k]) return false;
      continue;
    }
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

TriangleBvh::TriangleBvh(const std::vector<Eigen::Vector3f>& vertices,
                         const std::vector<std::array<std::int32_t, 3>>& faces) {
  triangles_.reserve(faces.size());
  centroids_.reserve(faces.size());
  for (const auto& f : faces) {
    triangles_.push_back({vertices[f[0]].cast<double>(), vertices[f[1]].cast<double>(),
                          vertices[f[2]].cast<double>()});
    const auto& t = triangles_.back();
    centroids_.push_back((t[0] + t[1] + t[2]) / 3.0);
  }
  order_.resize(faces.size());
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  if (!order_.empty()) build(0, static_cast<int>(order_.size()), 0);
}

int TriangleBvh::build(int first, int count, int depth) {
  Node node;
  Eigen::AlignedBox3d centres;
  for (int i = first; i < first + count; ++i) {
    for (const Vector3d& v : triangles_[order_[i]]) node.box.extend(v);
    centres.extend(centroids_[order_[i]]);
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= kLeafSize || depth >= kMaxDepth) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  int axis = 0;
  centres.diagonal().maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count,
                   [&](int a, int b) { return centroids_[a][axis] < centroids_[b][axis]; });
  const int left = build(first, half, depth + 1);
  const int right = build(first + half, count - half, depth + 1);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

template <class Visit>
void TriangleBvh::traverse(const Vector3d& origin, const Vector3d& dir, Visit&& visit) const {
  if (nodes_.empty()) return;
  const Vector3d inv_d = dir.cwiseInverse();
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const Node& n = nodes_[stack.back()];
    stack.pop_back();
    if (!ray_box(origin, inv_d, n.box)) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const double t = ray_triangle(origin, dir, triangles_[order_[i]]);
        if (t > 0 && !visit(t)) return;
      }
      continue;
    }
    stack.push_back(n.left);
    stack.push_back(n.right);
  }
}

int TriangleBvh::crossings(const Vector3d& origin, const Vector3d& dir) const {
  int n = 0;
  traverse(origin, dir, [&](double) {
    ++n;
    return true;
  });
  return n;
}

bool TriangleBvh::escapes(const Vector3d& origin, const Vector3d& dir) const {
  bool hit = false;
  traverse(origin, dir, [&](double) {
    hit = true;
    return false;
  });
  return !hit;
}

double TriangleBvh::first_hit(const Vector3d& origin, const Vector3d& dir) const {
  double best = std::numeric_limits<double>::infinity();
  traverse(origin, dir, [&](double t) {
    best = std::min(best, t);
    return true;
  });
  return std::isfinite(best) ? best : -1.0;
}

}  // namespace tofnav::model
