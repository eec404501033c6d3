#pragma once
// The instrument tracker's parameters (see tracker.hpp and docs/pose.md).

#include "pose/denoise.hpp"
#include "pose/detector.hpp"
#include "pose/icp.hpp"
#include "pose/mixed_pixels.hpp"
#include "pose/normals.hpp"
#include "pose/temporal.hpp"
#include "pose/verify.hpp"

namespace tofnav::pose {

struct TrackerParams {
  NormalParams normals;
  DetectorParams detector;
  IcpParams icp;
  VerifyParams verify;
  /// A pose is verified when its score (visible-surface share) reaches this and the
  /// free-space violations stay below `max_violation_share`.
  double min_score = 0.65;
  /// The same on a smoothed frame (see denoise_above_mm): the noise left is small against
  /// the tolerance, a true pose scores 0.92-0.99 on pmd-224 frames; an end-on view's wrong
  /// pose (the handle's disc explained by another cylinder) scored 0.80.
  double min_score_smoothed = 0.88;
  double min_support_share = 0.25;  ///< supported / camera-facing model points
  double max_violation_share = 0.06;
  /// On a smoothed frame the violations are counted a second time, on the frame as measured
  /// and at the base tolerance (verify.tolerance_mm): a violation there needs every pixel of
  /// its neighbourhood measured behind the model point (see verify_pose), which the noise
  /// alone hardly ever gives, while the tolerance widened for the smoothed depth let a cup
  /// slid 25-35 mm along its axis into the bone it sits in pass (pmd-224 handheld, no
  /// systematic error: those false poses had 10-28 such violations of about 200 points, the
  /// true poses at the same frames 0-3). The depth must be corrected (calib/distance): an
  /// uncorrected systematic error the size of the noise passes for free space. Pmd-224
  /// handheld, seeds 7/22/33/1/2/3/4, with the mixed pixels moved and the free-space pairs:
  /// false poses 3 of 700 frames with this test, 13 of 300 (seeds 7/22/33) without; counted
  /// on the depth with its mixed pixels moved instead, 21 of 700; over the anchor's points
  /// only, 7 of 300. 0 = off.
  double max_raw_violation_share = 0.06;
  double min_contour_share = 0.5;    ///< silhouette points with background behind them
  double min_contour_points = 0.02;  ///< silhouette points tested, x camera-facing points
  double min_normal_spread = 0.12;   ///< see Verification::normal_spread
  /// The same on a smoothed frame, where a box's edge, rounded by the noise and the smoothing,
  /// passes for the shaft: a cylinder seen from the side spreads its normals over half a
  /// circle (1 - 2/pi = 0.36), a 90 deg edge over a quarter (0.10). On pmd-224 at 1000 mm the
  /// true poses spread 0.25-0.42, poses along the lab table's front edge 0.12-0.16.
  double min_normal_spread_smoothed = 0.2;
  /// Camera-facing model points in the image, x verification points: a pose mostly outside
  /// the view is not verified.
  double min_facing_share = 0.2;
  /// The anchor region of the model (its reference point, the cup) must be seen and agree:
  /// score over it (see Verification::anchor_score) and supported anchor points, x the
  /// model's anchor verification points. A stretch of shaft on some cylinder is not a pose.
  /// The anchor must be in view (facing anchor points, x the model's anchor verification
  /// points) and either agree or be hidden behind an occluder (a hand over the cup): at
  /// least `min_anchor_occluded` of its facing points occluded, hardly any violated.
  double min_anchor_score = 0.75;
  double min_anchor_support = 0.1;
  /// The same for a pose tracked (not detected) on a smoothed frame: the smoothing flattens
  /// the inside of a cup a few pixels wide (at the true pose on pmd-224 at 1000 mm: anchor
  /// score 0.67-0.92, 14-25 supported of 154). Detections keep the stricter figures: relaxed
  /// for them too, lab pmd-224 at 1000 mm had 11 false poses instead of 1.
  double min_anchor_score_smoothed = 0.65;
  double min_anchor_support_smoothed = 0.09;
  double min_anchor_facing = 0.2;
  double min_anchor_occluded = 0.6;
  double hidden_anchor_max_violation = 0.03;  ///< with a hidden anchor: violation share ...
  double hidden_anchor_min_score = 0.9;       ///< ... score ...
  double hidden_anchor_min_contour = 0.8;     ///< ... and silhouette agreement; ...
  double hidden_anchor_max_near = 0.3;        ///< ... share of it hidden by a surface just in front
  double max_misaligned_share = 0.2;          ///< see Verification::misaligned_share
  /// The working volume: poses whose centre lies farther than this from the camera are not
  /// accepted (and detection samples no scene point beyond it). Surgical working distances
  /// are 0.3-1.2 m; walls and ceilings lie beyond.
  double max_depth_mm = 1600;
  /// The verification tolerance widens to this x ICP RMS where that is larger (noisy sensors).
  double noise_tolerance_factor = 2.5;
  double max_rms_mm = 4.0;  ///< ICP RMS above it fails verification
  /// Tracking is abandoned (re-detect) when ICP moves the pose more than this from the
  /// prediction (mm, deg).
  double max_track_step_mm = 60, max_track_step_deg = 25;
  /// Detection rounds (new random seed each) before a frame is given up.
  int detection_rounds = 2;
  /// The same on a smoothed frame: a few noisy pixels per cup make a round's samples land on it
  /// less often (lab pmd-224 corrected 700 mm, seeds 22/33: 94 / 95 % with 2 rounds, 97 / 97
  /// with 4; the detection frames' p95 at 1000 mm 520-620 -> 960-1240 ms).
  int detection_rounds_smoothed = 4;
  /// Frames whose depth noise in the working volume exceeds this (mm, 1 sigma, measured on
  /// the frame) are smoothed edge-preservingly before detection, tracking and verification
  /// (0 = never). Azure-class sensors measure about 2 mm, pmd-class 10-20 mm.
  double denoise_above_mm = 4.0;
  /// The verification's measured-normal baseline grows to this x the depth noise.
  double normal_baseline_noise = 6.0;
  DenoiseParams denoise;
  /// Mixed pixels (an outline's depth between the object and what lies behind, see
  /// mixed_pixels.hpp) are moved onto the surface in front on smoothed frames, for ICP, the
  /// smoothing and the verification. They are why pmd-224 at 1000 mm fell short: rendered
  /// without them (one ray per pixel) the lab scene there was recognised 99 % with no false
  /// pose, axis RMS 0.39 deg; with them the cup centre sat 4-5 mm too far along the line of
  /// sight on side views (noise alone, no systematic error), because the noise-wide ICP gate
  /// (3 x the noise) takes in the shaft's outline pixels, which all lie behind it. Lab pmd-224
  /// corrected, 100 frames, seeds 7/22/33 at 1000 mm, 7/11/22/33 at 700, 7/22 at 400
  /// (recognition %, false poses; axis RMS deg; centre RMS mm):
  ///   as measured:   1000 94,1 94,1 93,1; 0.68-0.70; 4.4-4.5 | 700 97,0 96,1 99,0 98,1;
  ///                  0.38-0.53; 2.4-2.8 | 400 99,0 99,0; 0.96-0.99; 0.9
  ///   moved:         1000 97,0 95,0 97,0; 0.56-0.58; 2.8-3.1 | 700 100,0 100,0 99,0 99,0;
  ///                  0.25-0.60; 1.5-1.8 | 400 100,0 100,0; 1.08-1.13; 1.0
  ///   left out:      1000 95,1 96,2 95,0; 0.48-0.50; 3.0-3.3 | 700 100,0 99,1 100,0 99,0 |
  ///                  400 100 100; but the pmd-224 handheld scene (no systematic error, seeds
  ///                  7/22/33) 48/51/48 % against 78/74/80 as measured (86/84/84 moved): ICP
  ///                  from a pose off along the axis runs on along a shaft without its sides
  ///                  (from 25 mm off, NoisyDepth.SlideSearch...: 160-200 mm, not 25-65).
  ///   moved only when the pixel is mostly the object's (its depth nearer the front): 1000 mm
  ///   seed 7 97 %, handheld seed 7 71 %.
  /// Left out, the jump at 40 mm: 400 98 97; at 15: 400 99 99; clear of 1.5 x the noise: 400
  /// s22 87 %, 700 s11 5 false; far flat 0.5: 1000 96 96 96 but seed 7 held a pose 77 deg off.
  /// Moved alone, ThrAcceptance.Pmd224 ended with the impactor unverified (no final record)
  /// and, tracked from a pose 25 mm off along the axis, ICP ran 170 mm along the shaft or
  /// stopped 12-16 mm off, verified: on with the free-space pairs (free_space_reach_smoothed)
  /// and the second look at the violations (max_raw_violation_share), see docs/pose.md.
  bool move_mixed_pixels = true;
  MixedPixelParams mixed;
  /// A tracked pose whose fit, to the depth with its mixed pixels moved, fails the second look
  /// at the violations (max_raw_violation_share) is fitted again to the depth as averaged,
  /// unmoved, and taken when that verifies. On single pmd-224 frames at 1000 mm the moved
  /// depth's fit from the true pose tilted 1 deg, its shaft and handle a pixel beside the
  /// measured ones (12 % seen through; the truth 0 %).
  bool unmoved_fallback = true;
  /// On a smoothed frame ICP still fits the raw depth (point-to-plane on the model's normals
  /// with robust weights: the noise averages out over the points), and its residual is then
  /// measured on the smoothed depth for verification. The smoothing flattens concave detail
  /// smaller than its window: ICP on it slid 6-12 mm along the axis of a cup seen from its
  /// opening on pmd-224 at 700 mm (raw: 1-2.5 mm).
  bool icp_on_raw = true;
  /// Noisy frames are averaged over time before the smoothing, per pixel while it holds
  /// still (see TemporalDepthFilter; frames <= 1: off). A ToF pixel's noise is temporal: the
  /// mean of 4 still frames has half of it, which the spatial smoothing cannot give without
  /// flattening a cup a few pixels wide. Pixels averaged over the whole window are smoothed
  /// with `denoise_averaged` (lighter), the others with `denoise`. The tolerances follow the
  /// larger noise left of the two (one frame's under `denoise`, for the defaults), so a moving
  /// instrument's pixels, which start over, are judged as before. With the tolerances at the
  /// lighter smoothing's factor on one frame's noise instead (twice the noise an averaged
  /// pixel has), lab pmd-224 at 1000 mm recognised 89 % as well but with 5-6 false poses
  /// instead of 1, and pmd-224 handheld 40 % instead of 56.
  /// Lab pmd-224 corrected, 1000 mm, seed 7 (those wider tolerances): 61 % before, 70 % with
  /// the averaging alone or the lighter smoothing alone, 94 % with both.
  TemporalParams temporal;
  /// ICP on a smoothed frame fits the averaged depth rather than the raw (icp_on_raw); on the
  /// raw depth lab pmd-224 at 1000 mm recognised 71-73 % instead of 89. (A surface moving
  /// slowly along the line of sight lags in the average, by less than the gate.)
  bool icp_on_averaged = true;
  /// The smoothing of pixels averaged over the whole window (`denoise` for the others).
  DenoiseParams denoise_averaged{1, 1.0, 2.5};
  /// IcpParams::incidence_weight on smoothed frames, for the tracked pose's ICP. It lowers
  /// the centre error of the poses recognised (lab pmd-224 corrected 1000 mm, seed 7: centre
  /// RMS 4.5 -> 3.7 mm) but the verification, tuned on the unweighted fit, recognised fewer
  /// (seeds 7 / 22: 84 / 87 % against 94 / 94 %; also on detection candidates: 86 / 88 %).
  bool incidence_weight_smoothed = false;
  /// IcpParams::silhouette_cos on smoothed frames, for the tracked pose's ICP (on the
  /// detection's candidates too: 1000 mm seed 7 89 %, not kept). Lab pmd-224 corrected, 100 frames,
  /// seeds 7/22/33 at 1000 mm, 7/11/22/33 at 700, 7/22 at 400 (recognition %, false poses; axis RMS
  /// deg; centre RMS mm):
  ///   off:   1000 94,1 94,1 93,1; 0.68-0.70; 4.4-4.5 | 700 97,0 96,1 99,0 98,1; 0.38-0.53;
  ///          2.4-2.8 | 400 99,0 99,0; 0.96-0.99; 0.9
  ///   0.4:   1000 94,0 94,2 93,1; 0.56-0.64; 3.7-4.0 | 700 98,0 97,0 99,0 98,0; 0.29-0.33;
  ///          1.7-1.9 | 400 98,0 100,0; 1.04-1.09; 0.9-1.1
  ///   0.3 / 0.35: 1000 94 91 92 / 93 92 91; 700 98 99 99 98 / 98 98 98 98, 0 false.
  ///   0.5: 1000 92 91 95; 700 98 94 93 98 (seed 22: 5 poses end over end).
  ///   0.5 on every part (silhouette_min_width_px 0): 1000 90 88 89; 700 98 94 93 98.
  /// Off: at 0.4 the pmd-224 handheld scene (no systematic error) is recognised less, seeds
  /// 7/22/33 74 / 65 / 74 % against 78 / 74 / 80 % off (`tofnav track`, seed 7: 49 % against
  /// 73), also with the pairs only while the depth is averaged over time (68 %).
  double silhouette_cos_smoothed = 0;
  /// IcpParams::free_space_reach_px on smoothed frames (ICP of tracked poses, of a detection's
  /// pose, of the confirmation's and of the slide search): ICP without them does not pay for
  /// the model points it moves into free space, and on pmd-224 at 1000 mm ran 70-157 mm along
  /// the shaft from the true pose. Lab pmd-224 corrected, 100 frames, with the mixed pixels
  /// moved and max_raw_violation_share (recognition %, all with 0 false poses unless given):
  ///   1000 mm seeds 7/22/33/1/2/3/4: 98 100 98 97(2 false) 98 96 97, axis RMS 0.49-0.56 deg,
  ///   centre RMS 2.7-3.4 mm (moved alone: 97 95 97 96 95 93 96; neither: 94 94 93, one
  ///   false pose each, 0.68-0.70 deg, 4.4-4.5 mm); 700 mm seeds 7/11/22/33: 100 100 99 99;
  ///   400 mm seeds 7/22: 100 100. Pmd-224 handheld (no systematic error), seeds
  ///   7/22/33/1/2/3/4: 87 82 82 84 84 85 76 %, 3 false poses of 700 frames (neither: 78 74 80
  ///   78 67 71 81 %, 12 false).
  /// "At its depth" within the gate (free_space_band 0): 1000 mm 98 98 99 but 700 mm 96 97 97
  /// 96 and handheld 3-5 false poses per 100 frames. Not "clearly behind" unless beyond 100 mm
  /// (against clutter just behind): no change. Tracked poses alone: 1000 mm 97 95.
  int free_space_reach_smoothed = 4;
  /// The free-space pairs in the end-over-end check's refinement too: they fit the turned pose
  /// to the lab's stand (a 24 mm rod under the clamp) as well as the true one, and the 700 mm
  /// block seen from 60 deg stayed ambiguous (turn ratio 0.85-0.91) for 3 frames: 700 mm
  /// seeds 7/11/22/33 96 96 97 97 % against 100 100 99 99 without.
  bool free_space_in_flip_check = false;
  /// The end-over-end check (see check_flip): on every detection and on every
  /// `flip_check_every`-th tracked frame (0 = never). A detected pose whose turn explains the
  /// depth at least `max_flip_ratio` as well as it does is ambiguous and stays `unverified`,
  /// unless the turn explains it clearly better (>= `switch_flip_ratio`) and verifies: then the
  /// turn is taken. A tracked pose whose turn explains the depth better than
  /// `max_tracked_flip_ratio` is dropped (re-detected next frame).
  int flip_check_every = 5;
  double max_flip_ratio = 0.8;
  double switch_flip_ratio = 1.25;
  double max_tracked_flip_ratio = 1.05;
  /// Confirmation over frames, on smoothed frames (a noisy, low-resolution sensor): one frame's
  /// verification of a cup a few noisy pixels wide is a small sample (at the true pose on
  /// pmd-224 at 1000 mm: score 0.80-0.88, anchor score 0.3-0.8 on 5-12 supported points), but
  /// detection from scratch (new random samples, new noise) landing on the same pose frame
  /// after frame is evidence that adds up. A detected candidate that passes every test but
  /// the score and the anchor's, and those at `confirm_min_score` and `confirm_min_anchor_score`
  /// (anchor support x the anchor's verification points), is tentative; it is taken when
  /// tentative or verified poses within `confirm_mm` / `confirm_deg` of it came out of each of
  /// the `confirm_frames` - 1 frames before (0 = no confirmation).
  int confirm_frames = 3;
  double confirm_min_score = 0.8;
  double confirm_min_anchor_score = 0.3;
  double confirm_min_anchor_support = 0.03;
  double confirm_mm = 10, confirm_deg = 5;
  /// On smoothed frames a detection's other end is also searched for by a detection around
  /// its silhouette (its best candidates with the other end join the end-over-end check).
  bool focused_flip_search = true;
  /// The slide search, on smoothed frames with a symmetric model: ICP does not pay for model
  /// points it moves into free space (their pairs are trimmed), so a long, thin, symmetric
  /// model slides along its axis until its cup rests on whatever noisy depth suits it (on
  /// pmd-224 at 1000 mm, 20-70 mm from the true pose on single frames, where the true pose
  /// left 0 free-space violations and the slid one 31). The verification's evidence
  /// (Verification::rank) is evaluated at axial offsets up to `slide_range_mm` in steps of
  /// `slide_step_mm`; the best, when it beats the pose by `slide_min_gain` points, is refined
  /// with the axial position locked (IcpParams::lock_axial) and taken when it still beats the
  /// pose. On detections.
  bool slide_search = true;
  /// The slide search on every candidate a detection refines, before its verification
  /// (slide_search alone: on the pose the detection keeps).
  bool slide_search_candidates = true;
  int slide_candidate_iterations = 8;  ///< the locked ICP's, on a candidate (verification points)
  double slide_range_mm = 40, slide_step_mm = 4, slide_min_gain = 3;
};

}  // namespace tofnav::pose
