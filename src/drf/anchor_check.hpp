#pragma once
// Does the DRF still sit where it sat on the bone? The surface around the DRF (the bone and what
// lies on it), captured once in DRF coordinates, is compared with every frame's depth: one
// Gauss-Newton step of point-to-plane ICP with projective association (Chen & Medioni 1992;
// the linearised twist of Low 2004) fits a small motion of that surface relative to the DRF,
// residuals beyond a gate (hands, instruments in front; surface that was hidden) left out.
// A hand-held camera or a patient moving on the table moves the DRF and the bone together: the
// surface stays put in DRF coordinates. A knock moves the DRF alone: the surface steps to a new
// place in DRF coordinates and stays there. What a fit cannot see (the surface sliding along
// itself, e.g. a plane shifted within the plane) is damped towards zero, never guessed.
//
// The check is a value: feed it every frame in which the reference is tracked; it captures the
// surface (the first frame with enough of it), learns the fit's zero over the next frames
// (the captured frame's own noise), then watches the mean fit of the last few frames (the DRF
// pose's own noise is not a motion; a knock is a step that stays). A frame whose own fit, or
// the mean, is beyond the limits is `suspect` at once: what it shows may be measured through a
// moved DRF, so nothing from it is current; so are the first frames after the DRF's pose
// jumped (its filter refused the jump: unverified), while the check catches up. After
// `confirm_frames` frames in a row beyond the limits (the mean) it reports `moved` once and, after
// a few frames for the DRF's filter to settle, captures again at the new place.

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "core/image.hpp"

namespace tofnav::drf {

struct AnchorCheckParams {
  bool enabled = true;           ///< run the check (FrameResult::drf_anchor)
  double inner_radius_mm = 40;   ///< surface nearer the DRF origin is left out (array, clamp)
  double outer_radius_mm = 200;  ///< surface farther from the DRF origin is left out
  int max_points = 2500;         ///< surface points kept at capture (evenly thinned)
  double normal_radius_mm = 20;  ///< normals and points from a plane fit over this radius
  int min_points = 120;          ///< fewer in-gate points in a frame: no verdict
  double gate_mm = 20;           ///< |point-to-plane residual| beyond this: not the surface
  double damping = 0.05;         ///< Tikhonov weight of the fit, x its mean diagonal
  int baseline_frames = 8;       ///< frames after the capture whose mean fit is the zero
  int smooth_frames = 4;         ///< the motion is the mean of the last n checked frames' fits
  double moved_mm = 2.5;         ///< surface motion (RMS along its normals) counted as moved
  double moved_deg = 3.0;        ///< surface rotation counted as moved
  double suspect_mm = 2.5;       ///< one frame's own surface motion beyond this: `suspect`
  double suspect_deg = 3.0;      ///< one frame's own surface rotation beyond this: `suspect`
  /// After the DRF pose was unverified (its filter refused a jump: a knock looks like one) and
  /// came back this far from where it was (mm at the DRF origin, or deg), checked frames that
  /// stay `suspect` while the DRF's filter settles and the check catches up.
  int doubt_after_jump_frames = 4;
  double jump_mm = 1.0;    ///< a DRF pose back this far from its last tracked one: a jump
  double jump_deg = 1.0;   ///< a DRF pose back turned this far from its last tracked one: a jump
  int confirm_frames = 2;  ///< frames in a row beyond the limits before `moved`
  int recapture_after_frames = 10;  ///< after `moved`, frames before the surface is captured again
};

enum class AnchorState {
  capturing,  ///< no surface captured yet (too little of it in view)
  baseline,   ///< learning the fit's zero
  watching,   ///< the DRF sits where it sat
  suspect,    ///< this frame's fit or the mean is beyond the limits: not confirmed yet
  moved,      ///< this frame: the DRF moved on the bone (then captured again)
};
const char* to_string(AnchorState state);

struct AnchorResult {
  AnchorState state = AnchorState::capturing;
  bool checked = false;       ///< enough surface in view for a verdict this frame
  int points = 0;             ///< surface points inside the gate
  double shift_mm = 0;        ///< RMS motion of the surface along its normals, from the zero
  double turn_deg = 0;        ///< rotation of the surface, from the zero
  double frame_shift_mm = 0;  ///< as shift_mm, this frame's fit alone
  double frame_turn_deg = 0;  ///< as turn_deg, this frame's fit alone
  int frames_beyond = 0;      ///< frames in a row beyond the limits
};

class AnchorCheck {
 public:
  explicit AnchorCheck(AnchorCheckParams params = {}) : params_(params) {}

  /// One frame whose reference pose is tracked (`reference_to_camera`: DRF -> depth camera).
  /// Pixels set in `exclude` (the tracked instrument: it is not bone) are neither captured as
  /// surface nor fitted.
  AnchorResult update(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                      const Eigen::Isometry3d& reference_to_camera,
                      const Image8* exclude = nullptr);
  /// A frame whose reference pose is unverified: if the pose comes back having jumped (jump_mm,
  /// jump_deg), the next doubt_after_jump_frames checked frames are `suspect`.
  void reference_unverified();
  /// Forget the surface: capture again from the next frame.
  void reset();

 private:
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  struct SurfacePoint {
    Eigen::Vector3d point, normal;  ///< DRF coordinates
  };
  struct Fit {
    /// [shift; rotation x scale_] of the surface about its centroid, DRF frame (mm; mm at the
    /// surface's RMS radius, so that both halves are damped alike)
    Vector6d twist = Vector6d::Zero();
    Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
    int points = 0;
  };
  /// After an unverified spell: did the pose come back elsewhere? (Arms doubt_.)
  void note_return(const Eigen::Isometry3d& reference_to_camera);
  bool capture(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
               const Eigen::Isometry3d& reference_to_camera, const Image8* exclude);
  Fit fit(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
          const Eigen::Isometry3d& reference_to_camera, const Image8* exclude) const;
  /// RMS motion along the normals of a twist over the patch.
  double normal_motion_mm(const Vector6d& twist, const Eigen::Matrix<double, 6, 6>& info,
                          int points) const;
  /// Rotation of a twist (its scaled half), degrees.
  double degrees_of(const Vector6d& twist) const;

  AnchorCheckParams params_;
  std::vector<SurfacePoint> surface_;
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();  ///< of surface_, DRF frame
  double scale_ = 1;                ///< RMS distance of surface_ from centroid_, mm
  std::vector<Vector6d> baseline_;  ///< fits while learning the zero
  std::deque<Vector6d> recent_;     ///< the last smooth_frames fits (watching)
  Vector6d zero_ = Vector6d::Zero();
  int beyond_ = 0;
  int settle_ = 0;                 ///< frames still to wait before capturing again after a move
  int doubt_ = 0;                  ///< checked frames still `suspect` after the DRF pose jumped
  bool unverified_since_ = false;  ///< the DRF pose was unverified since the last update
  std::optional<Eigen::Isometry3d> last_pose_;  ///< reference_to_camera of the last update
};

}  // namespace tofnav::drf
