#pragma once
// Runs a simulated scene through the instrument tracker and scores it against the truth.

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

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

/// The scene's frame source, rendered with `options` (default: the request's, e.g.
/// `systematic_error = false` for a diagnostic run without the ToF systematic distance error).
inline std::unique_ptr<sensor::FrameSource> scene_source(
    const sim::SceneRequest& request, std::optional<sim::RenderOptions> options = std::nullopt) {
  auto scene = sim::build_scene(request);
  if (!scene.ok()) throw std::runtime_error(scene.error());
  auto source = sim::make_source(std::move(*scene), request.preset,
                                 options ? *options : sim::render_options(request));
  if (!source.ok()) throw std::runtime_error(source.error());
  return std::move(*source);
}

/// Diagnostics of run_source, printed per frame.
struct RunDiagnostics {
  bool verbose = false;  ///< the result, its verification and the truth's
  bool oracle = false;   ///< with `verbose`: tracking from the true pose, on a copy of the tracker
  bool pixels = false;   ///< with `verbose`: compare_explanations of the estimate and the truth
};

/// Runs the tracker over every frame of `source` and scores it against the frames' truth.
/// The figures of a noisy sensor vary with the detector's seed (params.detector.seed):
/// measure more than one.
inline EvaluationReport run_source(sensor::FrameSource& source, const TrackerParams& params = {},
                                   const RunDiagnostics& diagnostics = {}) {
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
    if (diagnostics.verbose && diagnostics.oracle && truth) {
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
    if (diagnostics.verbose && truth) {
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
      if (diagnostics.pixels) {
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
                                  const TrackerParams& params = {},
                                  const RunDiagnostics& diagnostics = {}) {
  const std::unique_ptr<sensor::FrameSource> source = scene_source(request);
  return run_source(*source, params, diagnostics);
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
