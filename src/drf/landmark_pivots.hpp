#pragma once
// Landmarks digitised with a tracked stylus by pivoting on them: the tip stays still while the
// stylus turns. Still frames are those whose tip stays within `radius_mm` of the tips of its
// +-`half` neighbours; runs of still frames whose tips stay within `join_mm` of the run's mean
// form a group; a group is a pivot when the stylus turned by at least `min_pivot_deg` in it (a
// stylus merely lying still does not turn). Used on the PLUS landmark recording
// (tests/drf/plus_registration_test.cpp, the `real` experiment of tofnav eval).

#include <vector>

#include <Eigen/Core>

namespace tofnav::drf {

struct PivotGroupParams {
  int half = 3;                ///< neighbours each side that a still frame's tip must stay near
  double radius_mm = 1.0;      ///< their largest tip distance
  double join_mm = 3.0;        ///< largest distance of a still tip from its group's mean
  int min_frames = 15;         ///< shorter groups are left out
  double min_pivot_deg = 5.0;  ///< a group whose stylus turned less is not a pivot
};

struct StillGroup {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< the tip, averaged over the group
  int frames = 0;
  int first = 0, last = 0;  ///< frame indices
  double pivot_deg = 0.0;   ///< largest stylus rotation within the group from its first frame
};

/// Every still group of the tips (in the reference frame, mm) and the stylus rotations in the
/// same frame, one per recorded frame, in order.
std::vector<StillGroup> still_groups(const std::vector<Eigen::Vector3d>& tips,
                                     const std::vector<Eigen::Matrix3d>& stylus_in_reference,
                                     const PivotGroupParams& params = {});

/// The still groups in which the stylus pivoted (pivot_deg >= min_pivot_deg).
std::vector<StillGroup> pivot_groups(const std::vector<Eigen::Vector3d>& tips,
                                     const std::vector<Eigen::Matrix3d>& stylus_in_reference,
                                     const PivotGroupParams& params = {});

}  // namespace tofnav::drf
