#pragma once
// Fast verification of a pose hypothesis through the depth camera (Papazov and Burschka 2010):
// the model's camera-facing points are projected into the organised cloud; a point is
// supported when the measured depth there is within a tolerance of it, a free-space
// violation when the measurement lies behind it (the camera sees through where the model
// would be), occluded (neutral) when the measurement lies in front of it.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "pose/model.hpp"

namespace tofnav::pose {

struct VerifyParams {
  double tolerance_mm = 2.5;  ///< supported when |z_measured - z_model| <= this + rel x z
  double tolerance_rel = 0.002;
  double max_normal_cos = -0.05;  ///< a point faces the camera when n . view_dir <= this
  /// A point within tolerance counts as supported only when the measured surface normal
  /// (central differences over `normal_baseline_mm`) is within acos(this) of the model's.
  double min_normal_agreement = 0.5;
  double normal_baseline_mm = 8.0;
  /// Occluding contours: a visible model point seen at a grazing angle (|n . view| below
  /// this) is on the silhouette; just outside it (`contour_offset_px`) the measured surface
  /// must lie clearly behind the model (or be missing). This rejects poses sunk into a
  /// surface, which free-space violations alone cannot see.
  double contour_cos = 0.35;
  double contour_offset_px = 2.5;
  /// ... by more than this x the tolerance (the model's own shaft seen against its cup's
  /// inside has a few mm of depth behind it, not tens).
  double contour_margin = 1.0;
  /// Leave out the model points the model itself hides (see SelfOcclusion): they are neither
  /// facing, supported nor occluded. Costs a z-buffer per call: for final checks, not for
  /// the detector's thousands of hypotheses.
  bool self_occlusion = false;
  /// A measurement behind the model on a depth discontinuity (a 4-neighbour more than twice
  /// the tolerance away, or invalid) is neutral, not free space: at low resolution the
  /// silhouette's mixed pixels are a large share of a small object. And no normal is measured
  /// across a step (the centre off the neighbours' midpoints by more than the tolerance: a
  /// 3-pixel shaft in front of the cup); the depth agreement alone decides there.
  bool discontinuity_neutral = false;
  /// A measurement behind a model point seen at |n . view| below this is neutral, not free
  /// space: at grazing incidence the direct return is weak, and multipath (light from the
  /// surfaces the point faces) or a mixed pixel carries the depth tens of mm away.
  double grazing_cos = 0.4;
};

struct Verification {
  int facing = 0;             ///< model points facing the camera inside the image (and, with
                              ///< VerifyParams::self_occlusion, not hidden by the model)
  int in_view = 0;            ///< model points facing the camera inside the image
  int supported = 0;          ///< measured surface within tolerance
  int violated = 0;           ///< measured surface behind the model (free space)
  int missing = 0;            ///< no measurement at the pixel
  int occluded = 0;           ///< measured surface in front of the model
  int misaligned = 0;         ///< within tolerance, but the measured normal disagrees
  int contour = 0;            ///< visible silhouette points tested
  int contour_supported = 0;  ///< background behind (or no depth) just outside the silhouette
  /// supported / (supported + violated + misaligned + missing / 10): occlusion-invariant, 0..1
  /// (missing depth weighs little: ToF drops near-range, saturated and dark pixels)
  double score = 0;
  double violation_share = 0;   ///< violated / facing
  double support_share = 0;     ///< supported / facing
  double contour_share = 0;     ///< contour_supported / contour (0 when none)
  double misaligned_share = 0;  ///< misaligned / (supported + misaligned)
  /// Free-space violations on the frame as measured, at the base tolerance (the tracker's
  /// second look on a smoothed frame, see TrackerParams::max_raw_violation_share), / facing
  /// there; -1 when not measured.
  double raw_violation_share = -1;
  /// How well the supported points pin the translation down: the smallest eigenvalue of
  /// sum n n^T over their normals, / supported (0..1/3). Near 0 when all support comes from
  /// a cylinder (free to slide along it) or a plane: such a pose is not determined.
  double constraint = 0;
  /// The same counts over the anchor region of the model (Model::anchor): the reference
  /// point must be seen, not only some stretch of shaft that any cylinder matches.
  int anchor_in_view = 0;  ///< anchor points facing the camera in the image, hidden or not
  int anchor_facing = 0, anchor_supported = 0, anchor_violated = 0, anchor_misaligned = 0,
      anchor_missing = 0, anchor_occluded = 0;
  /// Anchor points occluded by a surface less than a tenth of the model's diameter in front:
  /// the signature of a pose pushed behind the object it should lie on (a hand over the cup
  /// hides it from further in front).
  int anchor_occluded_near = 0;
  double anchor_score = 0;  ///< as `score`, over the anchor region (0 when none facing)
  /// 1 - |mean of the supported points' normals|: near 0 when all support comes from one
  /// direction (a pose lying in or sunk into a plane), larger for a solid seen in relief.
  double normal_spread = 0;
  /// supported - 2 violated - misaligned + contour evidence: ranks hypotheses
  double rank() const {
    return supported - 2.0 * violated - misaligned + 2.0 * contour_supported -
           2.0 * (contour - contour_supported);
  }
};

/// Verifies `model_to_camera` using the model points listed in `indices` (all points when
/// empty). `tolerance_scale` widens the tolerance (coarse hypotheses).
Verification verify_pose(const Model& model, const std::vector<std::uint32_t>& indices,
                         const Eigen::Isometry3d& model_to_camera,
                         const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                         const VerifyParams& params = {}, double tolerance_scale = 1.0);

}  // namespace tofnav::pose
