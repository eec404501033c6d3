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
