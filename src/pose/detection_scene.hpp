#pragma once
// What detection reads of a frame beyond its points, computed once per frame and shared by
// every detection round and search on it: the pixels near depth discontinuities (where scene
// pairs are preferably drawn) and the scene normals (computed lazily, where pairs land).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "camera/cloud.hpp"
#include "pose/normals.hpp"

namespace tofnav::pose {

/// Pixels within `radius_mm` (at their depth) of a depth discontinuity or the edge of the
/// valid data: instruments stand out of their background, tables and walls mostly do not.
/// City-block distance in pixels (two-pass chamfer).
std::vector<std::uint8_t> near_depth_edges(const camera::OrganizedCloud& cloud, double fx,
                                           double radius_mm);

class DetectionScene {
 public:
  /// `edge_radius_mm` 0: no edge map.
  DetectionScene(const camera::OrganizedCloud& cloud, double fx, const NormalParams& params,
                 double edge_radius_mm);

  const camera::OrganizedCloud& cloud() const { return cloud_; }
  /// near_depth_edges at the radius given (empty without one).
  const std::vector<std::uint8_t>& near_edges() const { return near_; }
  double edge_radius_mm() const { return edge_radius_mm_; }
  const NormalParams& normal_params() const { return params_; }
  /// The normal at pixel (x, y), or nullptr where none can be estimated.
  const Eigen::Vector3f* normal(int x, int y);

 private:
  const camera::OrganizedCloud& cloud_;
  double fx_;
  NormalParams params_;
  double edge_radius_mm_;
  std::vector<std::uint8_t> near_;
  std::vector<std::uint8_t> state_;  ///< per pixel: 0 not computed, 1 valid, 2 none
  std::vector<Eigen::Vector3f> normals_;
};

}  // namespace tofnav::pose
