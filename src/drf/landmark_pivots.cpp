#include "drf/landmark_pivots.hpp"

#include <algorithm>
#include <numbers>

#include "geometry/rotation.hpp"

namespace tofnav::drf {
namespace {

std::vector<bool> still_frames(const std::vector<Eigen::Vector3d>& tips,
                               const PivotGroupParams& p) {
  const int n = static_cast<int>(tips.size());
  std::vector<bool> still(tips.size(), false);
  for (int i = p.half; i + p.half < n; ++i) {
    bool s = true;
    for (int k = i - p.half; k <= i + p.half && s; ++k)
      s = (tips[static_cast<std::size_t>(k)] - tips[static_cast<std::size_t>(i)]).norm() <=
          p.radius_mm;
    still[static_cast<std::size_t>(i)] = s;
  }
  return still;
}

double pivot_deg(const StillGroup& g, const std::vector<Eigen::Matrix3d>& stylus) {
  double deg = 0;
  for (int i = g.first; i <= g.last; ++i)
    deg = std::max(deg, geometry::rotation_angle(stylus[static_cast<std::size_t>(g.first)],
                                                 stylus[static_cast<std::size_t>(i)]) *
                            180.0 / std::numbers::pi);
  return deg;
}

}  // namespace

std::vector<StillGroup> still_groups(const std::vector<Eigen::Vector3d>& tips,
                                     const std::vector<Eigen::Matrix3d>& stylus_in_reference,
                                     const PivotGroupParams& params) {
  const std::vector<bool> still = still_frames(tips, params);
  std::vector<StillGroup> groups;
  StillGroup cur;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const auto close = [&] {
    if (cur.frames >= params.min_frames) {
      cur.mean = sum / cur.frames;
      cur.pivot_deg = pivot_deg(cur, stylus_in_reference);
      groups.push_back(cur);
    }
    cur = StillGroup{};
    sum.setZero();
  };
  for (std::size_t i = 0; i < tips.size() && i < stylus_in_reference.size(); ++i) {
    if (!still[i]) continue;
    if (cur.frames > 0 && (tips[i] - sum / cur.frames).norm() > params.join_mm) close();
    if (cur.frames == 0) cur.first = static_cast<int>(i);
    cur.last = static_cast<int>(i);
    sum += tips[i];
    ++cur.frames;
  }
  close();
  return groups;
}

std::vector<StillGroup> pivot_groups(const std::vector<Eigen::Vector3d>& tips,
                                     const std::vector<Eigen::Matrix3d>& stylus_in_reference,
                                     const PivotGroupParams& params) {
  std::vector<StillGroup> out;
  for (const StillGroup& g : still_groups(tips, stylus_in_reference, params))
    if (g.pivot_deg >= params.min_pivot_deg) out.push_back(g);
  return out;
}

}  // namespace tofnav::drf
