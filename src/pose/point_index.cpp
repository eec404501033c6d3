#include "pose/point_index.hpp"

#include <nanoflann.hpp>

namespace tofnav::pose {

struct PointIndex::Impl {
  // The dataset interface nanoflann asks for.
  struct Dataset {
    std::vector<Eigen::Vector3f> points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][int(dim)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Dataset>,
                                                   Dataset, 3, std::uint32_t>;

  explicit Impl(std::vector<Eigen::Vector3f> p)
      : data{std::move(p)}, tree(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {}

  Dataset data;
  Tree tree;
};

PointIndex::PointIndex(std::vector<Eigen::Vector3f> points)
    : impl_(std::make_unique<Impl>(std::move(points))) {}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

std::size_t PointIndex::size() const {
  return impl_->data.points.size();
}

const std::vector<Eigen::Vector3f>& PointIndex::points() const {
  return impl_->data.points;
}

bool PointIndex::nearest(const Eigen::Vector3f& query, std::uint32_t& index,
                         float& distance_sq) const {
  if (impl_->data.points.empty()) return false;
  nanoflann::KNNResultSet<float, std::uint32_t> result(1);
  result.init(&index, &distance_sq);
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  return result.size() == 1;
}

void PointIndex::within(const Eigen::Vector3f& query, float radius_mm,
                        std::vector<std::pair<std::uint32_t, float>>& out) const {
  out.clear();
  if (impl_->data.points.empty()) return;
  impl_->tree.radiusSearch(query.data(), radius_mm * radius_mm, out,
                           nanoflann::SearchParams(32, 0, false));
}

}  // namespace tofnav::pose
