#include "pipeline/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string_view>

#include "geometry/rigid.hpp"
#include "geometry/rotation.hpp"
#include "pipeline/instrument_checks.hpp"

namespace tofnav::pipeline {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

/// The instrument has a pose whose pixels the background does not learn: tracked, or refused
/// by a check but not a weak acquisition.
bool instrument_posed(const FrameResult& r, bool weak_acquisition) {
  return r.instrument.status == TrackStatus::tracking ||
         (r.instrument.status == TrackStatus::unverified && !weak_acquisition);
}

}  // namespace

const ToolPose* FrameResult::tool(const std::string& name) const {
  for (const ToolPose& t : tools) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::vector<double> row_major(const Eigen::Isometry3d& pose) {
  const auto m = geometry::to_row_major(pose);
  return {m.begin(), m.end()};
}

Status validate(const BackgroundConfig& c) {
  const auto bad = [](const char* field, const char* why) {
    return fail(std::string("background.") + field + ": " + why);
  };
  if (Status s = segment::validate(c.voxels); !s) return fail("background.voxels." + s.error());
  if (c.learn_every < 1) return bad("learn_every", "below 1");
  if (c.min_learnt < 0) return bad("min_learnt", "negative");
  if (!(c.instrument_margin_mm >= 0)) return bad("instrument_margin_mm", "negative");
  if (!(c.instrument_hold_ms >= 0)) return bad("instrument_hold_ms", "negative");
  if (!(c.min_foreground_share >= 0 && c.min_foreground_share <= 1))
    return bad("min_foreground_share", "outside 0 ... 1");
  return ok_status();
}

Result<Pipeline> Pipeline::create(const sensor::SourceInfo& info, PipelineConfig config) {
  if (info.rig.depth.width <= 0 || info.rig.depth.height <= 0) {
    return fail("pipeline: the source has no depth camera (" + info.description + ")");
  }
  if (Status s = validate(config.background); !s) return fail("pipeline: " + s.error());
  if (!config.tools.empty()) {
    bool found = false;
    for (const drf::MarkerGeometry& g : config.tools) {
      if (auto s = drf::validate(g); !s)
        return fail("pipeline: tool '" + g.name + "': " + s.error());
      found = found || g.name == config.reference;
    }
    if (!found) {
      return fail("pipeline: the reference '" + config.reference + "' is not among the tools");
    }
    if (auto s = drf::check_distinguishable(config.tools); !s) {
      return fail("pipeline: " + s.error());
    }
  } else if (!config.reference.empty()) {
    return fail("pipeline: a reference '" + config.reference + "' but no marker tools");
  }
  return Pipeline(info, std::move(config));
}

Pipeline::Pipeline(const sensor::SourceInfo& info, PipelineConfig config)
    : rig_(info.rig),
      rays_(info.rig.depth),
      config_(std::move(config)),
      anchor_(config_.drf_anchor),
      acquisition_(config_.acquisition) {
  if (!config_.tools.empty()) {
    drf_ = std::make_unique<drf::DrfTracker>(config_.tools, config_.reference, rig_.depth,
                                             config_.drf);
  }
  if (config_.instrument) {
    instrument_ = std::make_unique<pose::InstrumentTracker>(config_.instrument, config_.pose);
    if (drf_ && config_.background.enabled) {
      background_ = std::make_unique<segment::ReferenceVoxelBackground>(config_.background.voxels);
    }
    if (config_.detect_on_worker) {
      worker_ = std::make_unique<DetectionWorker>(config_.instrument, config_.pose, rig_.depth,
                                                  config_.detection_worker_nice);
    }
  }
}

const Image8& Pipeline::instrument_mask(const FrameResult& r) {
  if (!instrument_mask_) {
    instrument_mask_ = instrument_pixels(*config_.instrument, r.instrument.model_to_camera,
                                         rig_.depth, config_.background.instrument_margin_mm);
  }
  return *instrument_mask_;
}

FrameResult Pipeline::process(const sensor::Frame& frame) {
  const auto start = std::chrono::steady_clock::now();
  instrument_mask_.reset();
  FrameResult r;
  r.index = frame.index;
  r.t_ms = frame.t_ms;
  r.truth = frame.truth;

  const auto t = std::chrono::steady_clock::now();
  camera::backproject_into(frame.depth, rays_, rig_.depth_unit_mm, cloud_);
  const camera::OrganizedCloud& cloud = cloud_;
  r.valid_points = static_cast<int>(cloud.valid_count());
  r.times.cloud_ms = ms_since(t);

  if (drf_) process_drf(frame, cloud, r);
  if (instrument_) process_instrument(frame, cloud, r);
  if (drf_) check_anchor(cloud, r);
  r.times.total_ms = ms_since(start);
  return r;
}

void Pipeline::process_drf(const sensor::Frame& frame, const camera::OrganizedCloud& cloud,
                           FrameResult& r) {
  const auto t = std::chrono::steady_clock::now();
  const bool amplitude =
      frame.amplitude.width == frame.depth.width && frame.amplitude.height == frame.depth.height;
  drf::DrfFrameResult d;
  if (amplitude) {
    d = config_.use_color_cue && rig_.has_color() && !frame.color.empty()
            ? drf_->process(frame.amplitude, cloud, frame.color, rig_, frame.t_ms)
            : drf_->process(frame.amplitude, cloud, frame.t_ms);
  } else {
    d = drf_->process_centers({}, frame.t_ms);  // no amplitude: nothing measured, filters age
  }
  r.reference_status = d.status;
  r.reference_to_camera = d.reference_to_camera;
  r.reference_fre_mm = d.fre_mm;
  r.reference_markers = d.markers_used;
  for (const drf::ToolResult& tool : d.tools) {
    if (tool.name == config_.reference) r.reference_covariance = tool.covariance;
    r.tools.push_back({tool.name, tool.status, tool.tool_to_camera, tool.markers_used, tool.fre_mm,
                       tool.covariance});
  }
  r.times.drf_ms = ms_since(t);
}

void Pipeline::check_anchor(const camera::OrganizedCloud& cloud, FrameResult& r) {
  if (!config_.drf_anchor.enabled) return;
  if (r.reference_status == TrackStatus::unverified) anchor_.reference_unverified();
  if (r.reference_status != TrackStatus::tracking) return;
  const auto t = std::chrono::steady_clock::now();
  // The instrument, wherever it is posed, is not bone: moving over the surface it would read
  // as the surface moving.
  const bool posed = r.has_instrument && (r.instrument.status == TrackStatus::tracking ||
                                          r.instrument.status == TrackStatus::unverified);
  if (posed) {
    r.drf_anchor = anchor_.update(cloud, rig_.depth, r.reference_to_camera, &instrument_mask(r));
  } else {
    r.drf_anchor = anchor_.update(cloud, rig_.depth, r.reference_to_camera);
  }
  r.times.drf_ms += ms_since(t);
}

void Pipeline::process_instrument(const sensor::Frame& frame, const camera::OrganizedCloud& cloud,
                                  FrameResult& r) {
  const bool reference = drf_ && r.reference_status == TrackStatus::tracking;
  const Eigen::Isometry3d camera_to_reference = r.reference_to_camera.inverse();
  auto t = std::chrono::steady_clock::now();
  pose::FrameHints hints;
  // Worker mode: the tracker only tracks, which needs no mask; the mask is made where it is
  // needed (a detection job, the foreground share of a tracked pose).
  const Image8 foreground = foreground_hints(cloud, r, camera_to_reference, hints, !worker_);
  r.times.background_ms = ms_since(t);

  t = std::chrono::steady_clock::now();
  r.has_instrument = true;
  std::optional<DetectionFound> found =
      track_instrument(frame, cloud, foreground, hints, camera_to_reference, r);
  r.times.pose_ms = ms_since(t);

  t = std::chrono::steady_clock::now();
  const bool verified = r.instrument.status == TrackStatus::tracking;  // by the tracker
  const bool weak_acquisition =
      check_instrument(frame, cloud, foreground, reference, camera_to_reference, r);
  if (reference && verified && !weak_acquisition) {  // tracked, or refused by a check here
    held_model_to_reference_ = camera_to_reference * r.instrument.model_to_camera;
    held_t_ms_ = frame.t_ms;
  }
  pace_detection(r);
  if (worker_) {
    learn_background_worker(cloud, r, camera_to_reference, weak_acquisition, reference, found);
  } else if (background_ && reference &&
             reference_frames_++ % config_.background.learn_every == 0) {
    learn_background(cloud, r, camera_to_reference, weak_acquisition);
  }
  r.times.background_ms += ms_since(t);
  instrument_was_tracking_ = r.instrument.status == TrackStatus::tracking;

  if (drf_ && r.instrument.status == TrackStatus::tracking &&
      r.reference_status == TrackStatus::tracking) {
    r.impactor_to_reference = camera_to_reference * r.instrument.model_to_camera;
  }
}

Image8 Pipeline::foreground_hints(const camera::OrganizedCloud& cloud, const FrameResult& r,
                                  const Eigen::Isometry3d& camera_to_reference,
                                  pose::FrameHints& hints, bool make_mask) const {
  // The foreground: what the static scene learnt in the reference frame does not explain.
  Image8 foreground;
  if (background_ && background_->frames_learnt() >= config_.background.min_learnt) {
    if (!make_mask) {
      // (the flag alone)
    } else if (drf_ && r.reference_status == TrackStatus::tracking) {
      foreground = background_->foreground(cloud, camera_to_reference);
    } else {
      foreground = Image8(cloud.width, cloud.height);  // nothing to search: track only
    }
    hints.foreground_only = true;
  }
  return foreground;
}

std::optional<DetectionFound> Pipeline::track_instrument(
    const sensor::Frame& frame, const camera::OrganizedCloud& cloud, const Image8& foreground,
    pose::FrameHints hints, const Eigen::Isometry3d& camera_to_reference, FrameResult& r) {
  if (!foreground.pixels.empty()) hints.foreground = &foreground.pixels;
  // (foreground_only is set exactly when the background is learnt)
  r.foreground_used = hints.foreground_only && drf_ && r.reference_status == TrackStatus::tracking;
  const bool may_detect = detection_cooldown_ <= 0;
  if (detection_cooldown_ > 0) --detection_cooldown_;
  if (!worker_) {
    hints.allow_detection = may_detect;
    r.instrument = instrument_->process(cloud, rig_.depth, frame.t_ms, hints);
    return std::nullopt;
  }
  // Worker mode: the tracker only tracks; a finished detection is its prediction here, when
  // there is no pose of its own to track from.
  hints.allow_detection = false;
  job_submitted_ = false;
  std::optional<DetectionFound> found = worker_->take();
  const bool use_found = found && found->found && !instrument_was_tracking_;
  if (use_found) {
    hints.predicted_model_to_camera = found->model_to_camera;
    hints.report_prediction = true;  // a pose that does not hold here says why (`unverified`)
  }
  r.instrument = instrument_->process(cloud, rig_.depth, frame.t_ms, hints);
  if (found) r.instrument.redetected = true;  // the pipeline's pacing counts it as a detection
  if (r.instrument.status != TrackStatus::tracking && may_detect && !worker_->busy()) {
    pose::FrameHints job_hints;
    const Image8 mask = foreground_hints(cloud, r, camera_to_reference, job_hints, true);
    DetectionJob job{frame.index,           frame.t_ms,  cloud, mask.pixels,
                     hints.foreground_only, std::nullopt};
    if (drf_ && r.reference_status == TrackStatus::tracking) {
      job.camera_to_reference = camera_to_reference;
    }
    job_submitted_ = worker_->submit(std::move(job));
  }
  return found;
}

std::optional<double> Pipeline::instrument_share(const camera::OrganizedCloud& cloud,
                                                 const Image8& foreground,
                                                 const Eigen::Isometry3d& camera_to_reference,
                                                 const FrameResult& r) const {
  // Worker mode made no mask: the one of the pixels the share looks at.
  Image8 box_mask;
  if (foreground.pixels.empty()) {
    const segment::PixelBox box =
        foreground_share_box(*config_.instrument, r.instrument.model_to_camera, rig_.depth);
    box_mask = background_->foreground(cloud, camera_to_reference, &box);
  }
  return foreground_share(*config_.instrument, r.instrument.model_to_camera, cloud, rig_.depth,
                          foreground.pixels.empty() ? box_mask : foreground,
                          std::max(6.0, 2.5 * r.instrument.inlier_rms_mm));
}

bool Pipeline::check_instrument(const sensor::Frame& frame, const camera::OrganizedCloud& cloud,
                                const Image8& foreground, bool reference,
                                const Eigen::Isometry3d& camera_to_reference, FrameResult& r) {
  // A pose the checks below refuse: `unverified`, and the tracker searches afresh
  // (`keep_average`: it keeps the depth averaged over time).
  const auto refuse = [&](std::string_view why, bool keep_average) {
    r.instrument.status = TrackStatus::unverified;
    r.instrument.rejected = why;
    if (keep_average) {
      instrument_->forget_pose();
    } else {
      instrument_->reset();
    }
  };
  if (r.foreground_used && r.instrument.status == TrackStatus::tracking) {
    r.instrument_foreground_share = instrument_share(cloud, foreground, camera_to_reference, r);
    if (r.instrument_foreground_share.value_or(0) < config_.background.min_foreground_share) {
      refuse("foreground share", false);  // resting on static background: not the instrument
    }
  }
  // The end-over-end check ran in the tracker (pose::TrackerParams::flip.check_every).
  r.instrument_flip_ratio = r.instrument.flip_ratio;
  if (r.instrument.status != TrackStatus::tracking) {
    acquisition_.no_pose();
    return false;
  }
  // The instrument axis in the reference frame (in the camera's without one), for the
  // motion gate and the confirmation.
  const Eigen::Vector3d axis = (reference ? camera_to_reference.linear() * r.instrument.axis_camera
                                          : r.instrument.axis_camera)
                                   .normalized();
  const AcquisitionGate::Verdict v =
      acquisition_.judge(axis, frame.t_ms, reference, r.instrument.score,
                         r.instrument.verification.support_share, r.instrument.confirmed);
  r.instrument_axis_step_deg = v.axis_step_deg;
  r.instrument_confirmed = v.confirmed;
  if (!v.refused.empty()) refuse(v.refused, v.weak());
  return v.weak();
}

void Pipeline::pace_detection(FrameResult& r) {
  // Pacing: after detections that found nothing to track.
  if (r.instrument.status == TrackStatus::tracking) {
    failed_detections_ = 0;
  } else if (r.instrument.redetected &&
             ++failed_detections_ >= config_.acquisition.pace_after_failures) {
    detection_cooldown_ = std::max(0, config_.acquisition.redetect_every - 1);
  }
}

void Pipeline::learn_background_worker(const camera::OrganizedCloud& cloud, const FrameResult& r,
                                       const Eigen::Isometry3d& camera_to_reference,
                                       bool weak_acquisition, bool reference,
                                       std::optional<DetectionFound>& found) {
  if (!background_) return;
  if (found && !found->found && found->camera_to_reference) {
    deferred_empty_ = std::move(found);
    found.reset();
  }
  const bool posed = instrument_posed(r, weak_acquisition);
  if (posed && reference && reference_frames_++ % config_.background.learn_every == 0) {
    learn_due_ = true;
  }
  if (job_submitted_) return;  // this frame's heavy step was the job's mask
  if (deferred_empty_) {
    const Eigen::Isometry3d& pose = *deferred_empty_->camera_to_reference;
    const auto held = held_instrument_pixels(deferred_empty_->t_ms, pose);
    background_->learn(deferred_empty_->cloud, rig_.depth, pose, held ? &*held : nullptr);
    deferred_empty_.reset();
    return;
  }
  if (learn_due_ && posed && reference) {
    learn_background(cloud, r, camera_to_reference, weak_acquisition);
    learn_due_ = false;
  }
}

void Pipeline::learn_background(const camera::OrganizedCloud& cloud, const FrameResult& r,
                                const Eigen::Isometry3d& camera_to_reference,
                                bool weak_acquisition) {
  // Not learnt: the pixels around an instrument pose, unless it is a weak acquisition
  // refused above (a pose on unlearnt static scene would otherwise keep it unlearnt); else
  // around where one was posed last, for a while.
  if (instrument_posed(r, weak_acquisition)) {
    background_->learn(cloud, rig_.depth, camera_to_reference, &instrument_mask(r));
    return;
  }
  const auto held = held_instrument_pixels(r.t_ms, camera_to_reference);
  background_->learn(cloud, rig_.depth, camera_to_reference, held ? &*held : nullptr);
}

std::optional<Image8> Pipeline::held_instrument_pixels(
    double t_ms, const Eigen::Isometry3d& camera_to_reference) const {
  if (!held_model_to_reference_ || t_ms - held_t_ms_ > config_.background.instrument_hold_ms)
    return std::nullopt;
  return instrument_pixels(*config_.instrument,
                           camera_to_reference.inverse() * *held_model_to_reference_, rig_.depth,
                           config_.background.instrument_margin_mm);
}

}  // namespace tofnav::pipeline
