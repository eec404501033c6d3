#pragma once
// The pipeline's acceptance of a pose the instrument tracker verified, over time: the motion
// gate against the last pose taken and the confirmation by the previous frame's pose
// (AcquisitionConfig). Pure bookkeeping on axes and times, so that it is tested on them.

#include <optional>
#include <string_view>

#include <Eigen/Core>

namespace tofnav::pipeline {

/// Checks of a newly detected instrument pose before it is accepted as `tracking`.
struct AcquisitionConfig {
  // The end-over-end check runs in the tracker: pose::TrackerParams::flip.check_every.
  /// After `pace_after_failures` detections in a row that found nothing to track, the next
  /// detections from scratch run on every n-th frame only (tracking from the last pose still
  /// runs on every frame): while the instrument is away, detection would otherwise dominate
  /// the frame time. A single failed detection (one frame's noise, a moment of occlusion) is
  /// retried on the next frame.
  int redetect_every = 3;
  int pace_after_failures = 3;
  /// Motion gate, in the reference frame: the cup's axis cannot turn faster than a hand turns
  /// it. A pose whose axis is more than `gate_margin_deg` + `max_turn_rate_deg_s` x (time
  /// since the last accepted pose) away from the last accepted one is not accepted (the
  /// reversed-axis poses of a half-hidden impactor). 0 = no gate.
  double max_turn_rate_deg_s = 90;
  double gate_margin_deg = 20;
  /// Confirmation: a `tracking` pose is confirmed (FrameResult::instrument_confirmed) when the
  /// previous frame (at most `confirm_max_gap_ms` before) had a `tracking` pose whose axis lies
  /// within `confirm_step_deg` + `confirm_rate_deg_s` x the time between them. Only confirmed
  /// poses give a current navigation reading: one frame of latency after an acquisition, and
  /// an ICP still converging on a moving cup is not shown. The pose's status is the tracker's
  /// (and the checks' above): a first acquisition is `tracking`, not yet confirmed.
  /// confirm_step_deg 0 = every tracked pose is confirmed.
  double confirm_step_deg = 1.0;
  double confirm_rate_deg_s = 60;
  double confirm_max_gap_ms = 100;
  /// ... and only a pose with at least this share of its camera-facing points supported by
  /// the depth (pose::Verification::support_share): with most of the instrument hidden the
  /// tracker may hold it (pose::AcceptParams::min_support_share 0.25), but it is not shown.
  double min_shown_support_share = 0.3;
  /// A pose not confirmed (a first acquisition) stays `tracking` only with a verification score
  /// of at least `acquire_min_score`, or when the tracker confirmed it over frames itself
  /// (pose::PoseResult::confirmed); a weaker one is `unverified` ("acquisition") and confirms
  /// nothing. `tofnav track` on azure-nfov recordings (lab 700 mm, occlusion 30 %, handheld,
  /// thr): the 42 true first acquisitions scored 0.929-0.989, the 6 wrong ones 0.752-0.833 (a
  /// cup entering the view at the image border 19 deg off, a cup "found" on the pelvis).
  double acquire_min_score = 0.9;
};

class AcquisitionGate {
 public:
  explicit AcquisitionGate(const AcquisitionConfig& config) : config_(config) {}

  static constexpr std::string_view kTurnRate = "turn rate";  ///< the gate: tracker reset
  /// A weak acquisition: the tracker forgets the pose, keeping its averaged depth.
  static constexpr std::string_view kWeak = "acquisition";

  struct Verdict {
    std::string_view refused;             ///< "" (taken), kTurnRate or kWeak
    bool confirmed = false;               ///< shown: agrees with the previous frame's pose
    std::optional<double> axis_step_deg;  ///< from the last pose taken, when gated
    bool weak() const { return refused == kWeak; }
  };

  /// A pose the tracker verified at `t_ms`: its axis (in the reference frame when `gated`, the
  /// reference tracked; else the camera's), its verification score and support share, and
  /// whether the tracker confirmed it over frames itself.
  Verdict judge(const Eigen::Vector3d& axis, double t_ms, bool gated, double score,
                double support_share, bool tracker_confirmed);
  /// A frame without a verified pose: the next pose has no previous one to agree with.
  void no_pose() { previous_axis_.reset(); }

 private:
  AcquisitionConfig config_;
  std::optional<Eigen::Vector3d> taken_axis_;  ///< the last pose taken (gated), and its time
  double taken_t_ms_ = 0;
  std::optional<Eigen::Vector3d> previous_axis_;  ///< the previous frame's pose, and its time
  double previous_t_ms_ = 0;
};

}  // namespace tofnav::pipeline
