#pragma once
// Point-to-plane ICP (seed 1.3.3), Gauss-Newton with a small Levenberg damping, projective
// association through the depth camera (each camera-facing model point is projected into the
// organised cloud; the nearest measured point in a small window is its partner), Tukey
// weights and trimming with a gate that shrinks with the residual.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "pose/model.hpp"

namespace tofnav::pose {

struct IcpParams {
  int max_iterations = 30;      ///< 0: no step, the residual at the initial pose (gate min_gate_mm)
  double initial_gate_mm = 20;  ///< pairs farther apart are trimmed (first iteration)
  double min_gate_mm = 4;       ///< the gate shrinks to max(this, 3 x RMS)
  int search_radius_px = 1;     ///< association window around the projection
  double converged_mm = 0.005;  ///< step below it (translation and rotation x diameter) stops
  double damping = 1e-6;        ///< Levenberg damping relative to the Hessian's trace
  int min_inliers = 12;
  /// Model points hidden behind the model's own surface (the inside of the cup behind its
  /// rim) take no part (see SelfOcclusion).
  bool self_occlusion = true;
  /// The translation along this camera-frame direction is pinned (a fit of the other
  /// degrees of freedom at a position along it chosen elsewhere, see
  /// TrackerParams::slide_search); zero = none.
  Eigen::Vector3d locked_direction = Eigen::Vector3d::Zero();
  /// Weights each pair by the inverse of its depth variance under a shot-noise-limited ToF
  /// pixel: variance ~ 1 / amplitude ~ 1 / cos(incidence) (the sensor noise model of
  /// sim/tof_model.hpp, sd ~ amplitude^-0.5), so pairs on the grazing flanks of a cylinder,
  /// whose depth is the noisiest, weigh least. ICP from the true pose on pmd-224 lab frames
  /// at 1000 mm leaves the cup centre biased away from the camera (across the axis) by 0.5 mm
  /// on noise-free frames and 2.9 mm on 4-frame means of noisy ones (gate 15 mm); these
  /// weights take that to 1.8 mm (centre RMS 3.4 -> 2.7 mm). The flank pairs carry the bias:
  /// without the pairs under cos 0.6 it is 0.4 mm, but their lateral constraint is lost
  /// (RMS 7.6 mm on single frames). Off in the tracker (TrackerParams::incidence_weight_smoothed).
  bool incidence_weight = false;
  /// Silhouette pairs: an outer model point seen at a grazing angle (incidence cosine below
  /// this) is paired not with a depth but with the measured silhouette: the step from the
  /// object (a pixel measuring at most the gate behind the point) to
  /// what lies behind, found along the point's projected normal within silhouette_reach_px;
  /// its residual is the distance to the step along the normal (to a pixel, whatever the depth
  /// noise). Without a step in reach (the outline runs on into another object) the point is
  /// paired by depth. The flank pixels of a thin shaft are the noisiest and, at its outline,
  /// mixed with the background behind; paired by depth they pull the fit away from the camera.
  /// ICP from the true pose on 4-frame means of pmd-224 lab frames at 1000 mm (gate 15 mm):
  /// bias across the axis 2.86 -> 0.90 mm, centre RMS 3.36 -> 1.91 mm at 0.5; at the gate the
  /// tracker uses there (65 mm) 3.13 -> 1.29, 3.62 -> 2.35. 0 = off.
  double silhouette_cos = 0;
  int silhouette_reach_px = 4;
  double silhouette_gate_px = 2;  ///< Tukey scale of a silhouette pair's residual
  /// Only where the model's part is at least this many pixels wide at the point's depth
  /// (twice its distance from a symmetric model's axis): the outline of a thinner part is a
  /// pixel or two of mixed depth, no step to find (the impactor's 12 mm shaft is 2.2 px at
  /// 1000 mm on pmd-224). 0 = everywhere.
  double silhouette_min_width_px = 3;
  /// Free-space pairs: a model point whose pixel measures clearly behind it (beyond the gate,
  /// or nothing: the depth camera sees through where the model says it is solid) and has no
  /// depth partner in its window is pulled across the line of sight (in the image plane's
  /// direction) to the nearest pixel within this reach that measures at its depth (within
  /// `free_space_band` x min_gate_mm), by the image distance to that pixel's near edge at the
  /// point's depth, Tukey-weighted on reach + 1 pixels. Without them such a point is merely
  /// dropped, and ICP pays nothing for moving a thin symmetric model along its axis into free
  /// space (PoseIcp.FreeSpacePairsTakeBackASlideTheDepthCannotSee: a box seen face on, slid
  /// 8 mm sideways, stays 8 mm off without them and comes back to within a pixel with them).
  /// They are not depth residuals: no part of rms_mm or inliers. 0 = off.
  int free_space_reach_px = 0;
  /// "At its depth" for the free-space pairs: within this x min_gate_mm (0: the current gate,
  /// which is wider in the first iterations).
  double free_space_band = 1;
};

struct IcpResult {
  Eigen::Isometry3d model_to_camera = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;
  int inliers = 0;
  double rms_mm = 0;  ///< point-to-plane residual RMS of the inliers
};

/// Refines `initial` (model -> camera). `foreground`, when given, limits association to
/// pixels flagged 1; `subset`, when given, uses only those model points (e.g. the thinner
/// verification points: a coarse, 4x cheaper refinement of detection candidates).
IcpResult refine_icp(const Model& model, const Eigen::Isometry3d& initial,
                     const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                     const IcpParams& params = {},
                     const std::vector<std::uint8_t>* foreground = nullptr,
                     const std::vector<std::uint32_t>* subset = nullptr);

}  // namespace tofnav::pose
