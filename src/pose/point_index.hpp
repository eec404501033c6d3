#pragma once
// A kd-tree over 3D points (nanoflann) for unorganised clouds: nearest neighbour and radius
// queries. The tree owns a copy of its points; nanoflann stays out of this header.

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace tofnav::pose {

class PointIndex {
 public:
  explicit PointIndex(std::vector<Eigen::Vector3f> points);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  std::size_t size() const;
  const std::vector<Eigen::Vector3f>& points() const;
  /// The nearest point (index, squared distance); false when the index is empty.
  bool nearest(const Eigen::Vector3f& query, std::uint32_t& index, float& distance_sq) const;
  /// All points within `radius_mm` (index, squared distance), unsorted; replaces `out`.
  void within(const Eigen::Vector3f& query, float radius_mm,
              std::vector<std::pair<std::uint32_t, float>>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tofnav::pose
