#pragma once
// The whole rigid marker model fitted to all of a found tool's pixels at once, instead of one
// 3D centre per sphere followed by Horn. On a coarse sensor (pmd-224 class: a sphere is 2-3
// pixels wide at 800 mm, 8-9 mm depth noise) a sphere's own depth is worthless and each
// plate-derived centre shares the same plane, so per-centre covariances treated as independent
// overstate the information and the Kalman filter trusts a noisy tilt. Here one Gauss-Newton
// over the six pose parameters minimises, jointly,
//
//   sum_i |P_i (R m_i + p)|^2 / s_i^2          every matched sphere: distance of the model
//                                              centre from its blob's ray (P_i projects across
//                                              the ray; s_i = sigma_px |R m_i + p| / f)
// + sum_j rho((n . (q_j - p) + h) / sigma_j)   every plate pixel q_j: distance from the model's
//                                              plate plane (tool z = -h, n = R e_z), robust rho
//
// with sigma_j = sigma_0 sqrt(a_ref / a_j) from the pixel's amplitude a_j (ToF depth noise
// falls with the square root of the returned light) and sigma_0 estimated from the plate
// residuals themselves (median absolute deviation), so the pose covariance, the inverse of the
// Gauss-Newton information, is the data's own. The plate pixels are re-selected at every
// iteration (inside the plate's outline in the tool's XY, shrunk by half a pixel footprint,
// away from the spheres and their posts).

#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "core/image.hpp"
#include "drf/marker_geometry.hpp"
#include "drf/marker_pose.hpp"

namespace tofnav::drf {

struct ModelFitParams {
  bool enabled = true;
  /// Blob-centre uncertainty, px (the binary outline of a saturated sphere: ~0.1-0.15 px).
  double lateral_sigma_px = 0.12;
  /// The plate outline beyond the markers' bounding box, mm, when the geometry does not
  /// declare one (MarkerGeometry::plate_margin).
  double default_plate_margin_mm = 0.0;
  /// Extra inset from the plate's edge beyond half a pixel footprint, mm (mixed pixels).
  double edge_inset_mm = 1.0;
  /// Points within the sphere radius + this of a marker's axis are left out (sphere, post).
  double clearance_mm = 2.5;
  /// Plate candidates farther than this from the starting pose's plane are not considered.
  double search_gate_mm = 30.0;
  /// Huber threshold, in robust sigmas; residuals beyond `reject_sigmas` get no weight.
  double huber_sigmas = 2.0;
  double reject_sigmas = 4.0;
  int iterations = 6;
  /// Converged (no further iteration) when a step moves less than both of these, mm and rad
  /// (the step after such a one is ~1e-5 mm: the third and later of thr's fits).
  double converged_mm = 1e-3;
  double converged_rad = 1e-5;
  int min_plate_points = 30;
  /// The fit may move the start by at most this (else: not trusted, the start is kept).
  double max_shift_mm = 20.0;
  double max_rotation_deg = 10.0;
};

struct ModelFit {
  bool ok = false;
  std::string reason;
  MarkerPoseFit fit;  ///< pose, covariance [dp; dtheta], chi2 (lateral + plate), dof
  int plate_points = 0;
  double plate_sigma_mm = 0.0;  ///< robust depth sigma of the plate at the reference amplitude
  double lateral_rms_px = 0.0;  ///< of the sphere residuals
};

/// `measured_index[i]`: the blob of model marker i among `blob_centers` (px), or -1.
/// `amplitude` may be empty (then every plate pixel has the same weight).
ModelFit fit_tool_model(const MarkerGeometry& tool, const Eigen::Isometry3d& start,
                        const std::vector<int>& measured_index,
                        const std::vector<Eigen::Vector2d>& blob_centers,
                        const camera::OrganizedCloud& cloud, const Image16& amplitude,
                        const camera::PinholeCamera& camera, const ModelFitParams& params = {});

}  // namespace tofnav::drf
