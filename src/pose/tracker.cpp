#include "pose/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <span>
#include <stdexcept>

#include "pose/detect_step.hpp"
#include "pose/flip_step.hpp"
#include "pose/other_end_search.hpp"
#include "pose/prepared_frame.hpp"
#include "pose/track_frame.hpp"
#include "pose/track_step.hpp"

namespace tofnav::pose {
namespace {

void check_sizes(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                 const FrameHints& hints) {
  if (cloud.width != camera.width || cloud.height != camera.height) {
    throw std::invalid_argument("InstrumentTracker: cloud and camera sizes differ");
  }
  if (hints.foreground != nullptr && hints.foreground->size() != cloud.points.size()) {
    throw std::invalid_argument("InstrumentTracker: foreground mask size differs from the cloud");
  }
}

bool tracking(const std::optional<Reported>& r) {
  return r && r->status == TrackStatus::tracking;
}

/// The reported pose as the tracker's result (the flags are the caller's to set).
PoseResult result(const Model& model, const std::optional<Reported>& report) {
  PoseResult out;
  if (!report) return out;
  const IcpResult& icp = report->pose.icp;
  out.status = report->status;
  out.model_to_camera = icp.model_to_camera;
  out.axis_camera = (icp.model_to_camera.linear() * model.symmetry_axis).normalized();
  out.score = report->pose.verification.score;
  out.inlier_rms_mm = icp.rms_mm;
  out.inliers = icp.inliers;
  out.verification = report->pose.verification;
  out.slid = report->pose.slid;
  out.rejected = to_string(report->rejection);
  return out;
}

}  // namespace

InstrumentTracker::InstrumentTracker(std::shared_ptr<const Model> model,
                                     const TrackerParams& params)
    : model_(std::move(model)), params_(params), temporal_(params.noisy.temporal) {
  if (!model_ || model_->points.empty()) {
    throw std::invalid_argument("InstrumentTracker: empty model");
  }
}

void InstrumentTracker::reset() {
  temporal_.reset();
  forget_pose();
}

void InstrumentTracker::forget_pose() {
  searched_in_vain_ = false;
  confirmation_.clear();
  motion_.forget();
}

DetectOutcome InstrumentTracker::detect_from_scratch(const TrackFrame& frame,
                                                     const FrameHints& hints, double t_ms,
                                                     bool confirming) {
  const bool recent = motion_.seen_within(t_ms, frame.params().full_search_within_ms);
  const bool give_up = searched_in_vain_ && !recent;
  DetectOutcome detected = detect_pose(frame, hints, detections_, confirming, give_up, recent);
  if (!give_up && !tracking(detected.report)) searched_in_vain_ = true;
  return detected;
}

PoseResult InstrumentTracker::process(const camera::OrganizedCloud& raw_cloud,
                                      const camera::PinholeCamera& depth_camera, double t_ms,
                                      const FrameHints& hints) {
  const auto start = std::chrono::steady_clock::now();
  check_sizes(raw_cloud, depth_camera, hints);
  const PreparedFrame prepared = prepare_frame(raw_cloud, t_ms, params_, temporal_);
  const FrameParams effective = frame_params(params_, prepared);
  const TrackFrame frame(*model_, depth_camera, prepared, effective);
  const TrackerParams& p = frame.params();

  std::optional<Reported> report = track_from_predictions(
      frame, motion_.predictions(*model_, t_ms, hints.predicted_model_to_camera),
      hints.report_prediction);
  const bool detecting = !tracking(report) && hints.allow_detection;
  const bool confirming = frame.noisy() && p.noisy.confirm.frames > 0;
  DetectOutcome detected;
  if (detecting) {
    detected = detect_from_scratch(frame, hints, t_ms, confirming);
    if (detected.report) report = detected.report;
  }
  // The chains are kept on a verified frame too: a wrong end verified once must not break the
  // true pose's chain.
  std::vector<Confirmation::Chain> chains = confirmation_.chain(frame, detected.tentative);
  bool confirmed = false;
  if (!tracking(report)) {
    if (std::optional<Reported> c = Confirmation::confirm(frame, chains)) {
      report = c;
      confirmed = true;
      detected.opposite.clear();
    }
  }
  if (tracking(report) && detecting && frame.noisy() && p.noisy.focused_flip_search) {
    const PoseResult found = result(*model_, report);
    std::vector<Eigen::Isometry3d> others =
        search_other_end(frame, found.model_to_camera, found.axis_camera, detections_);
    detected.opposite.insert(detected.opposite.begin(), others.begin(), others.end());
  }
  std::optional<double> flip_ratio;
  bool flipped = false;
  if (tracking(report) && p.flip.check_every > 0 &&
      (detecting || ++tracked_since_flip_check_ >= p.flip.check_every)) {
    tracked_since_flip_check_ = 0;
    // After a detection, its candidates with the other end are alternatives too.
    const std::span<const Eigen::Isometry3d> alternatives(
        detected.opposite.data(),
        detecting ? std::min<std::size_t>(detected.opposite.size(), 7) : 0);
    const FlipOutcome flip = check_end_over_end(frame, report->pose, detecting, alternatives);
    flip_ratio = flip.ratio;
    if (flip.turned) {
      report = Reported{*flip.turned, TrackStatus::tracking, Rejection::none};
      flipped = true;
    } else if (flip.rejection != Rejection::none) {
      report->status = TrackStatus::unverified;
      report->rejection = flip.rejection;
    }
    if (flip.wrong_end_tracked) motion_.forget();
  }

  const bool verified = tracking(report);
  confirmation_.remember(confirming ? std::move(chains) : std::vector<Confirmation::Chain>{},
                         verified ? std::optional(report->pose.icp.model_to_camera) : std::nullopt,
                         p.noisy.confirm.frames);
  if (verified) {
    searched_in_vain_ = false;
    motion_.remember(report->pose.icp.model_to_camera, t_ms, detecting);
  } else {
    motion_.gap();
  }
  PoseResult out = result(*model_, report);
  out.redetected = detecting;
  out.denoised = prepared.smoothed;
  out.mixed_pixels = prepared.mixed_pixels;
  out.confirmed = confirmed;
  out.flip_ratio = flip_ratio;
  out.flipped = flipped;
  out.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace tofnav::pose
