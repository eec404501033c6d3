#pragma once
// Runs a simulated scene through the instrument tracker and scores it against the truth.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <type_traits>

#include "camera/cloud.hpp"
#include "pose/evaluation.hpp"
#include "pose/render.hpp"
#include "pose/tracker.hpp"
#include "sim/impactor.hpp"
#include "sim/simulator.hpp"

namespace tofnav::pose::test {

inline std::shared_ptr<const Model> impactor_model() {
  static const std::shared_ptr<const Model> model = [] {
    auto m = build_model(sim::impactor_mesh());
    if (!m.ok()) throw std::runtime_error(m.error());
    return std::make_shared<const Model>(std::move(m.value()));
  }();
  return model;
}

inline std::string fmt3(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.1f %.1f %.1f)", v.x(), v.y(), v.z());
  return b;
}

/// The scene's frame source; TOFNAV_POSE_SYSTEMATIC=0 renders it without the ToF systematic
/// distance error (wiggling, offset, trend), the random noise kept, TOFNAV_POSE_NOISE=0 without
/// the random noise, TOFNAV_POSE_SUPERSAMPLING sets the rays per pixel (n x n): diagnostic
/// switches.
inline std::unique_ptr<sensor::FrameSource> scene_source(const sim::SceneRequest& request) {
  auto scene = sim::build_scene(request);
  if (!scene.ok()) throw std::runtime_error(scene.error());
  sim::RenderOptions options = sim::render_options(request);
  if (const char* env = std::getenv("TOFNAV_POSE_SYSTEMATIC"); env && std::string(env) == "0")
    options.systematic_error = false;
  if (const char* env = std::getenv("TOFNAV_POSE_NOISE"); env && std::string(env) == "0")
    options.random_noise = false;
  // One ray per pixel (1): no mixed pixels at outlines (see TrackerParams::move_mixed_pixels).
  if (const char* env = std::getenv("TOFNAV_POSE_SUPERSAMPLING"))
    options.supersampling = std::atoi(env);
  auto source = sim::make_source(std::move(*scene), request.preset, options);
  if (!source.ok()) throw std::runtime_error(source.error());
  return std::move(*source);
}

/// Sets `value` from the environment variable `name` when it is set (bool: non-zero).
template <class T>
void override_from_env(const char* name, T& value) {
  const char* env = std::getenv(name);
  if (env == nullptr) return;
  if constexpr (std::is_same_v<T, bool>) {
    value = std::atoi(env) != 0;
  } else if constexpr (std::is_integral_v<T>) {
    value = static_cast<T>(std::atoi(env));
  } else {
    value = static_cast<T>(std::atof(env));
  }
}

/// Runs the tracker over every frame of `source` and scores it against the frames' truth.
/// Diagnostic switches: TOFNAV_POSE_SEED sets the detector's random seed (the figures of a
/// noisy sensor vary with it: measure more than one), TOFNAV_POSE_CONFIRM the confirmation
/// over frames (TrackerParams::confirm_frames), TOFNAV_POSE_FOCUSED=0 turns the focused
/// search for the other end off (TrackerParams::focused_flip_search), TOFNAV_POSE_SLIDE the slide
/// search (0 off, 1 on detections, 2 on tracked frames too, 3 on
/// every detection candidate, 4 with the full ICP there), TOFNAV_POSE_SLIDE_RANGE its range (mm),
/// TOFNAV_POSE_SLIDE_TRACKED=1 the search on tracked frames alone (slide_search_tracked),
/// TOFNAV_POSE_TEMPORAL the temporal averaging's window (TrackerParams::temporal, 1 = off),
/// TOFNAV_POSE_ICP_AVERAGED=0 fits ICP to the raw depth, TOFNAV_POSE_ICP_RADIUS sets its
/// association window, TOFNAV_POSE_DENOISE_RADIUS / _SIGMA set the lighter smoothing of averaged
/// pixels (TrackerParams::denoise_averaged), TOFNAV_POSE_ROUNDS the detection rounds on smoothed
/// frames (TrackerParams::detection_rounds_smoothed); with TOFNAV_POSE_VERBOSE, TOFNAV_POSE_ORACLE
/// tracks each frame from its true pose on a copy of the tracker (where ICP takes the truth, and
/// why it fails verification), TOFNAV_POSE_PIXELS prints the pixel comparison
/// (compare_explanations) of the estimate and the truth at three tolerance scales.
/// TOFNAV_POSE_INCIDENCE=1 weights ICP's pairs by incidence (incidence_weight_smoothed),
/// TOFNAV_POSE_SILHOUETTE the silhouette pairs' cosine (silhouette_cos_smoothed), with
/// _SILHOUETTE_REACH / _SILHOUETTE_WIDTH their reach and the narrowest part (px).
/// TOFNAV_POSE_ANCHOR_SCORE, _MIN_SCORE_SMOOTHED and _CONFIRM_SCORE set the verification's
/// min_anchor_score, min_score_smoothed and confirm_min_score. TOFNAV_POSE_MIXED=1 moves the
/// mixed pixels (TrackerParams::move_mixed_pixels), _MIXED_JUMP / _MIXED_CLEAR / _MIXED_FLAT set
/// MixedPixelParams. TOFNAV_POSE_FREE_SPACE sets the free-space pairs' reach (px, 0 = off;
/// free_space_reach_smoothed), _FREE_SPACE_BAND their depth band (IcpParams::free_space_band),
/// _FREE_SPACE_FLIP=1 takes them into the end-over-end check; TOFNAV_POSE_RAW_VIOLATION sets
/// max_raw_violation_share (0 = off), TOFNAV_POSE_UNMOVED_FALLBACK=0 turns unmoved_fallback off.
inline EvaluationReport run_source(sensor::FrameSource& source, TrackerParams params = {}) {
  if (const char* env = std::getenv("TOFNAV_POSE_SEED")) {
    params.detector.seed = std::strtoull(env, nullptr, 10);
  }
  override_from_env("TOFNAV_POSE_CONFIRM", params.confirm_frames);
  override_from_env("TOFNAV_POSE_TEMPORAL", params.temporal.frames);
  override_from_env("TOFNAV_POSE_ROUNDS", params.detection_rounds_smoothed);
  override_from_env("TOFNAV_POSE_DENOISE_RADIUS", params.denoise_averaged.radius_px);
  override_from_env("TOFNAV_POSE_DENOISE_SIGMA", params.denoise_averaged.spatial_sigma_px);
  override_from_env("TOFNAV_POSE_ICP_AVERAGED", params.icp_on_averaged);
  override_from_env("TOFNAV_POSE_ICP_RADIUS", params.icp.search_radius_px);
  if (const char* env = std::getenv("TOFNAV_POSE_SLIDE")) {
    params.slide_search = std::atoi(env) >= 1;
    params.slide_search_candidates = std::atoi(env) >= 3;
    if (std::atoi(env) == 4) params.slide_candidate_iterations = params.icp.max_iterations;
  }
  override_from_env("TOFNAV_POSE_SLIDE_RANGE", params.slide_range_mm);
  override_from_env("TOFNAV_POSE_INCIDENCE", params.incidence_weight_smoothed);
  override_from_env("TOFNAV_POSE_SILHOUETTE", params.silhouette_cos_smoothed);
  override_from_env("TOFNAV_POSE_SILHOUETTE_REACH", params.icp.silhouette_reach_px);
  override_from_env("TOFNAV_POSE_SILHOUETTE_WIDTH", params.icp.silhouette_min_width_px);
  override_from_env("TOFNAV_POSE_FREE_SPACE", params.free_space_reach_smoothed);
  override_from_env("TOFNAV_POSE_FREE_SPACE_BAND", params.icp.free_space_band);
  override_from_env("TOFNAV_POSE_FREE_SPACE_FLIP", params.free_space_in_flip_check);
  override_from_env("TOFNAV_POSE_RAW_VIOLATION", params.max_raw_violation_share);
  override_from_env("TOFNAV_POSE_UNMOVED_FALLBACK", params.unmoved_fallback);
  override_from_env("TOFNAV_POSE_FOCUSED", params.focused_flip_search);
  override_from_env("TOFNAV_POSE_ANCHOR_SCORE", params.min_anchor_score);
  override_from_env("TOFNAV_POSE_MIN_SCORE_SMOOTHED", params.min_score_smoothed);
  override_from_env("TOFNAV_POSE_CONFIRM_SCORE", params.confirm_min_score);
  override_from_env("TOFNAV_POSE_MIXED", params.move_mixed_pixels);
  override_from_env("TOFNAV_POSE_MIXED_JUMP", params.mixed.min_jump_mm);
  override_from_env("TOFNAV_POSE_MIXED_CLEAR", params.mixed.clear_noise);
  override_from_env("TOFNAV_POSE_MIXED_FLAT", params.mixed.far_flat_share);
  const sensor::SourceInfo& info = source.info();
  const camera::RayTable rays(info.rig.depth);
  InstrumentTracker tracker(impactor_model(), params);
  PoseEvaluation evaluation;
  while (auto next = source.next()) {
    if (!next->ok()) throw std::runtime_error(next->error());
    const sensor::Frame& frame = next->value();
    const camera::OrganizedCloud cloud =
        camera::backproject(frame.depth, rays, info.rig.depth_unit_mm);
    const sensor::ObjectTruth* truth = nullptr;
    if (frame.truth) {
      auto it = frame.truth->objects.find("impactor");
      if (it != frame.truth->objects.end()) truth = &it->second;
    }
    if (std::getenv("TOFNAV_POSE_ORACLE") != nullptr && truth) {
      // Where tracking from the true pose goes, on a copy of the tracker (same history).
      InstrumentTracker oracle = tracker;
      FrameHints hints;
      hints.predicted_model_to_camera = truth->to_camera;
      hints.allow_detection = false;
      hints.report_prediction = true;
      const PoseResult o = oracle.process(cloud, info.rig.depth, frame.t_ms, hints);
      const PoseError e = pose_error(o.model_to_camera, truth->to_camera);
      const Verification& v = o.verification;
      std::printf(
          "oracle %d %s%s%s score %.2f rms %.2f axis %.2f centre %.2f | support %.2f viol %.3f "
          "contour %.2f (%d) spread %.2f mis %.2f anchor %.2f (%d/%d of %d)\n",
          frame.index, std::string(to_string(o.status)).c_str(), o.rejected.empty() ? "" : ": ",
          std::string(o.rejected).c_str(), o.score, o.inlier_rms_mm, e.axis_deg, e.centre_mm,
          v.support_share, v.violation_share, v.contour_share, v.contour, v.normal_spread,
          v.misaligned_share, v.anchor_score, v.anchor_supported, v.anchor_facing,
          v.anchor_in_view);
    }
    const PoseResult r = tracker.process(cloud, info.rig.depth, frame.t_ms);
    evaluation.add(r.status, r.model_to_camera, truth ? &truth->to_camera : nullptr,
                   truth ? truth->visible_fraction : 0.0, r.ms);
    if (std::getenv("TOFNAV_POSE_VERBOSE") != nullptr && truth) {
      const PoseError e = pose_error(r.model_to_camera, truth->to_camera);
      std::printf(
          "frame %d %s redet %d score %.2f rms %.2f inl %d axis %.2f centre %.2f vis %.2f ms "
          "%.1f flip %.2f%s%s%s\n",
          frame.index, std::string(to_string(r.status)).c_str(), int(r.redetected), r.score,
          r.inlier_rms_mm, r.inliers, e.axis_deg, e.centre_mm, truth->visible_fraction, r.ms,
          r.flip_ratio.value_or(-1),
          r.flipped ? " turned"
          : r.slid  ? " slid"
                    : "",
          r.rejected.empty() ? "" : " rejected: ", std::string(r.rejected).c_str());
      {
        const Verification& v = r.verification;
        std::printf(
            "   tracker's: facing %d supported %d violated %d occluded %d | support %.2f viol "
            "%.3f contour %.2f (%d) spread %.2f mis %.2f anchor %.2f (%d/%d of %d, occluded %d "
            "near %d) raw viol %.3f\n",
            v.facing, v.supported, v.violated, v.occluded, v.support_share, v.violation_share,
            v.contour_share, v.contour, v.normal_spread, v.misaligned_share, v.anchor_score,
            v.anchor_supported, v.anchor_facing, v.anchor_in_view, v.anchor_occluded,
            v.anchor_occluded_near, v.raw_violation_share);
      }
      const Eigen::Vector3d truth_axis =
          truth->to_camera.linear() * impactor_model()->symmetry_axis.normalized();
      std::printf("   est t %s axis %s | truth t %s axis %s\n",
                  fmt3(r.model_to_camera.translation()).c_str(), fmt3(r.axis_camera).c_str(),
                  fmt3(truth->to_camera.translation()).c_str(), fmt3(truth_axis).c_str());
      for (const auto* pose : {&r.model_to_camera, &truth->to_camera}) {
        const Verification v = verify_pose(*impactor_model(), impactor_model()->verify_points,
                                           *pose, cloud, info.rig.depth, params.verify);
        std::printf(
            "   facing %d supported %d violated %d misaligned %d occluded %d missing %d contour "
            "%d/%d spread %.2f\n",
            v.facing, v.supported, v.violated, v.misaligned, v.occluded, v.missing,
            v.contour_supported, v.contour, v.normal_spread);
      }
      if (std::getenv("TOFNAV_POSE_PIXELS") != nullptr) {
        ModelDepth a, b;
        render_model_depth(*impactor_model(), r.model_to_camera, info.rig.depth, a);
        render_model_depth(*impactor_model(), truth->to_camera, info.rig.depth, b);
        for (double scale : {1.0, 3.0, 6.0}) {
          const PixelComparison c =
              compare_explanations(a, b, cloud, info.rig.depth, params.verify, scale);
          std::printf(
              "   pixels x%.0f: est %.0f (expl %d viol %d mis %d) truth %.0f (expl %d viol %d mis "
              "%d) region %d overlap %d\n",
              scale, c.a.evidence(), c.a.explained, c.a.violated, c.a.misaligned, c.b.evidence(),
              c.b.explained, c.b.violated, c.b.misaligned, c.region, c.overlap);
        }
      }
    }
  }
  return evaluation.report();
}

inline EvaluationReport run_scene(const sim::SceneRequest& request,
                                  const TrackerParams& params = {}) {
  const std::unique_ptr<sensor::FrameSource> source = scene_source(request);
  return run_source(*source, params);
}

inline void print_report(const std::string& name, const EvaluationReport& r) {
  std::printf(
      "[pose] %s: frames %d visible %d recognition %.4f false %.4f (%d) axis rms %.3f max %.3f "
      "deg, centre rms %.3f max %.3f mm, ms median %.1f p95 %.1f\n",
      name.c_str(), r.frames, r.visible_frames, r.recognition_rate, r.false_pose_rate,
      r.false_poses, r.axis_error_deg.rms, r.axis_error_deg.max, r.position_error_mm.rms,
      r.position_error_mm.max, r.ms_median, r.ms_p95);
}

}  // namespace tofnav::pose::test
