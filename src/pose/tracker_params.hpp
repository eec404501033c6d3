#pragma once
// The instrument tracker's parameters, grouped by stage (see tracker.hpp; the figures behind
// the defaults are in docs/pose.md and docs/notes/pose-experiments.md). Millimetres unless
// the name says otherwise; "shares" are 0..1.

#include "pose/denoise.hpp"
#include "pose/detector.hpp"
#include "pose/icp.hpp"
#include "pose/mixed_pixels.hpp"
#include "pose/normals.hpp"
#include "pose/temporal.hpp"
#include "pose/verify.hpp"

namespace tofnav::pose {

/// The anchor region of the model (its reference point, the cup) must be in view and agree,
/// or be hidden behind an occluder (a hand over the cup): a stretch of shaft is not a pose.
/// Counts are x the model's anchor verification points.
struct AnchorParams {
  double min_score = 0.75;             ///< Verification::anchor_score, when not hidden
  double min_support = 0.1;            ///< supported anchor points, when not hidden
  double min_facing = 0.2;             ///< facing anchor points in the image (in view)
  double min_occluded = 0.6;           ///< hidden: occluded share of its facing points, at least
  double hidden_max_near = 0.3;        ///< hidden: share of those behind a surface just in front
  double hidden_max_violation = 0.03;  ///< hidden: the pose's violation share, at most
  double hidden_min_score = 0.9;       ///< hidden: the pose's score, at least
  double hidden_min_contour = 0.8;     ///< hidden: the pose's contour share, at least
};

/// Stage "accept / reject" (acceptance.hpp): the tests a verified pose must pass, in order.
struct AcceptParams {
  double min_facing_share = 0.2;      ///< camera-facing model points in the image, x verify points
  double min_support_share = 0.25;    ///< supported / camera-facing model points
  double max_violation_share = 0.06;  ///< seen through (free space) / camera-facing points
  double max_raw_violation_share = 0.06;  ///< the same on a noisy frame as measured, 0 = off
  double min_contour_share = 0.5;         ///< silhouette points with background behind them
  double min_contour_points = 0.02;       ///< silhouette points tested, x camera-facing points
  double min_normal_spread = 0.12;        ///< Verification::normal_spread (a cylinder's: 0.36)
  double max_rms_mm = 4.0;                ///< ICP residual RMS
  double max_misaligned_share = 0.2;      ///< Verification::misaligned_share
  double min_score = 0.65;                ///< Verification::score (visible-surface share)
  AnchorParams anchor;
};

/// The verification's tolerances at the frame's noise (TrackFrame::verify_setup).
struct ToleranceParams {
  double rms_factor = 2.5;       ///< the tolerance widens to this x ICP RMS where larger
  double normal_baseline = 6.0;  ///< measured-normal baseline, at least this x the depth noise
};

/// Stage "track from the prediction" (track_step.hpp).
struct TrackStepParams {
  double max_step_mm = 60;   ///< ICP moving the centre farther from the prediction: re-detect
  double max_step_deg = 25;  ///< ... or turning it more
};

/// Stage "end-over-end check" (flip_step.hpp, check_flip).
struct FlipParams {
  int check_every = 5;         ///< tracked frames between checks (0 = never); every detection
  double max_ratio = 0.8;      ///< a detection whose turn explains this much as well: ambiguous
  double switch_ratio = 1.25;  ///< ... this much better: the turn is taken (if it verifies)
  double max_tracked_ratio = 1.05;  ///< a tracked pose whose turn explains more: dropped
};

/// Stage "confirm" (confirmation.hpp), on noisy frames: a detected candidate that passes every
/// test but the score's and the anchor's, those at the figures below, is tentative; it is taken
/// when poses near it came out of each of the `frames` - 1 frames before.
struct ConfirmParams {
  int frames = 3;                    ///< consecutive frames (0 = no confirmation)
  double min_score = 0.8;            ///< a tentative pose's score, at least
  double min_anchor_score = 0.3;     ///< its anchor score, at least
  double min_anchor_support = 0.03;  ///< its supported anchor points, x anchor verify points
  double near_mm = 10;               ///< "near": centres within this ...
  double near_deg = 5;               ///< ... and axes within this
};

/// The slide search (slide.hpp), on noisy frames with a symmetric model.
struct SlideParams {
  bool enabled = true;        ///< on the pose a detection keeps
  bool on_candidates = true;  ///< on every candidate a detection refines, before its verification
  int candidate_iterations = 8;  ///< the locked ICP's on a candidate (verification points)
  double range_mm = 40;          ///< offsets searched along the axis, each way
  double step_mm = 4;            ///< between offsets
  double min_gain = 3;           ///< Verification::rank points to beat the pose by
};

/// Noisy frames (a pmd-class sensor, 10-20 mm of noise against an azure-class 2 mm): what is
/// done differently on a frame whose depth noise over the working volume exceeds `above_mm`.
struct NoisyParams {
  double above_mm =
      4.0;  ///< depth noise (1 sigma, measured on the frame) that makes it noisy; 0 = never
  // Stage "prepare": the frame averaged over time, its mixed pixels moved, smoothed.
  TemporalParams temporal;  ///< per-pixel averaging while still (frames <= 1: off)
  DenoiseParams denoise;    ///< smoothing of pixels not averaged over the window
  DenoiseParams denoise_averaged{1, 1.0, 2.5};  ///< smoothing of pixels averaged over the window
  bool move_mixed_pixels = true;                ///< outline pixels moved onto the surface in front
  MixedPixelParams mixed;                       ///< which pixels are mixed
  // ICP.
  bool icp_on_raw = true;       ///< ICP fits the unsmoothed depth (residual scaled to the smoothed)
  bool icp_on_averaged = true;  ///< ... the depth averaged over time, not the single frame
  int free_space_reach_px = 4;  ///< IcpParams::free_space_reach_px (free-space pairs)
  bool unmoved_fallback = true;  ///< a tracked fit failing the raw violations refitted unmoved
  // Stricter acceptance of a pose on a noisy frame.
  double min_score = 0.88;                   ///< AcceptParams::min_score
  double min_normal_spread = 0.2;            ///< AcceptParams::min_normal_spread
  double tracked_anchor_min_score = 0.65;    ///< AnchorParams::min_score, for a tracked pose
  double tracked_anchor_min_support = 0.09;  ///< AnchorParams::min_support, for a tracked pose
  int detection_rounds = 4;                  ///< TrackerParams::detection_rounds
  double give_up_keep_share = 0.5;           ///< DetectorParams::give_up_keep_share
  /// VerifyParams::grazing_cos: 0, every measurement behind the model counts (at pmd-224's
  /// noise and resolution, neutral grazing points let end-over-end and shifted poses verify).
  double grazing_cos = 0;
  ConfirmParams confirm;
  SlideParams slide;
  bool focused_flip_search = true;  ///< a detection's other end searched for around it
  /// A detection whose turn explains switch_ratio x more but does not verify is refused, not
  /// left to the ranks (FlipParams).
  bool refuse_unverified_turn = true;
};

struct TrackerParams {
  NormalParams normals;
  DetectorParams detector;
  IcpParams icp;
  VerifyParams verify;
  ToleranceParams tolerance;
  AcceptParams accept;
  TrackStepParams track;
  int detection_rounds = 2;  ///< detections (new random seed each) before a frame is given up
  /// Detections within this long (ms) after the last verified pose, and the first after a
  /// verified pose or a reset, search to the end; later ones, after a full search found
  /// nothing, give up on evidence (DetectorParams::give_up_*).
  double full_search_within_ms = 3000;
  /// Rounds of a detection within full_search_within_ms after the last verified pose, at least:
  /// the instrument is likely still in view, turned or partly hidden.
  int recent_detection_rounds = 4;
  double max_depth_mm =
      1600;  ///< working volume: farther poses refused, farther points not sampled
  FlipParams flip;
  NoisyParams noisy;
};

}  // namespace tofnav::pose
