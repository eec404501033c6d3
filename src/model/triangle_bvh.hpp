#pragma once
// A bounding-volume hierarchy over a mesh's triangles for ray queries: how many triangles a ray
// crosses (the parity of a point inside a closed surface) and whether it escapes. Median split
// on the longest axis; Moller & Trumbore (1997) ray-triangle test in double.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace tofnav::model {

class TriangleBvh {
 public:
  /// `faces` index `vertices`; every index must be valid and every vertex used finite.
  TriangleBvh(const std::vector<Eigen::Vector3f>& vertices,
              const std::vector<std::array<std::int32_t, 3>>& faces);

  /// Triangles crossed by the ray origin + t dir, t > 0 (dir need not be unit).
  int crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  /// True when the ray origin + t dir, t > 0, meets no triangle.
  bool escapes(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  /// The smallest t > 0 at which the ray meets a triangle; negative when it meets none.
  double first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int first = 0, count = 0;  ///< leaf: triangles [first, first + count) of order_
    int left = -1, right = -1;
  };
  template <class Visit>
  void traverse(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, Visit&& visit) const;
  int build(int first, int count, int depth);

  std::vector<std::array<Eigen::Vector3d, 3>> triangles_;
  std::vector<Eigen::Vector3d> centroids_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

}  // namespace tofnav::model
