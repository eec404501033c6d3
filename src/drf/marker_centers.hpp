#pragma once
// 3D centres of retro-reflective spheres from amplitude blobs and the organised depth cloud.
// The blob itself usually has no valid depth (saturated); around it lie valid points on the
// sphere's rim (grazing incidence, not saturated) and on whatever carries it (the plate).
// The centre is sought on the viewing ray d through the blob's sub-pixel centre (the blob
// centre is the projection of the sphere centre to well under a pixel): c = t d. A point p on
// the visible hemisphere satisfies |p - t d| = r, i.e. t = p.d + sqrt(r^2 - rho^2), rho = |p -
// (p.d) d| its distance from the ray; points with rho <= r give one estimate each and the robust
// mean of those estimates is t (a known-radius sphere fit constrained to the ray). Without such
// points the centre falls back on the ring depth behind the sphere, t = (median ring depth)
// / d_z - fallback_offset, with a large uncertainty along the ray so the pose fit leans on the
// precise lateral position instead. The covariance is sigma_lat^2 (I - d d^T) + sigma_t^2 d d^T.
//
// Sphere-likeness: the blob's equivalent radius must be within [min_size_ratio, max_size_ratio]
// of the projected sphere radius f r / z at the found depth (for blobs large enough to tell).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "drf/blob_detection.hpp"
#include "drf/measured_marker.hpp"

namespace tofnav::drf {

struct CenterParams {
  double ring_px = 3.0;           ///< search radius beyond the blob's radius, px
  double depth_sigma = 2.0;       ///< per-pixel ToF depth noise, mm
  double lateral_sigma_px = 0.1;  ///< blob-centre uncertainty, px
  /// Points up to r + this from the ray count as rim, mm. 0 is exact: whatever is seen beside a
  /// sphere lies outside its silhouette cone, farther than r from the centre's ray.
  double rim_tolerance = 0.0;
  int min_rim_points = 2;  ///< fewer: fall back on the ring depth
  /// Fallback: the centre lies this far in front of the median ring depth (mm); the plate
  /// behind a sphere on a short post. The fallback sigma along the ray is `fallback_sigma`.
  /// Unset: 0 here; DrfTracker takes its reference tool's MarkerGeometry::plate_offset (the
  /// ring around a sphere is mostly its plate).
  std::optional<double> fallback_offset;
  double fallback_sigma = 6.0;
  double min_size_ratio = 0.4;  ///< blob radius / expected radius
  double max_size_ratio = 2.5;
  double min_expected_radius_px = 2.0;  ///< below this the size test is skipped (too few pixels)
};

struct MarkerCenter {
  bool ok = false;
  std::string reason;  ///< why not, e.g. "no valid depth around the blob"
  Blob blob;
  MeasuredMarker marker;  ///< camera frame, mm, with covariance
  int rim_points = 0;     ///< sphere-surface points used (0: ring-depth fallback)
  double expected_radius_px = 0.0;
};

/// One result per blob, in order.
std::vector<MarkerCenter> locate_markers(const std::vector<Blob>& blobs,
                                         const camera::OrganizedCloud& cloud,
                                         const camera::PinholeCamera& camera, double sphere_radius,
                                         const CenterParams& params = {});

/// Moves a centre onto the ray of a colour-camera blob (second cue): the least-squares point
/// that balances the centre's own covariance against the colour ray (lateral sigma of the
/// colour camera at that distance); returns the updated marker.
MeasuredMarker fuse_color_ray(const MeasuredMarker& marker, const Eigen::Vector3d& ray_origin,
                              const Eigen::Vector3d& ray_direction, double lateral_sigma);

}  // namespace tofnav::drf
