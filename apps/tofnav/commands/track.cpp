// tofnav track DIR [--model MESH] [--tools FILE...] [--reference NAME] [--calibration RIG.json]
// [--json | --json-out OUT.jsonl] [--report OUT.json]: tracks the cup impactor (issue 4) and the
// marker tools, the pelvic DRF among them (issue 5), in every frame of a recording, through the
// same pipeline::Pipeline as `tofnav navigate`. One JSON line per frame, with `reference_to_camera`
// (the DRF, filtered), `impactor_to_reference` when both are tracked in that frame and `rejected`
// (why an `unverified` pose was not taken, see pose::PoseResult::rejected) and `confirmed` (a
// `tracking` pose the previous frame's agrees with: what a navigation display shows as current; a
// first acquisition is `tracking`, not yet confirmed); with ground truth in DIR, a report of
// recognition, false poses, axis and centre errors, the DRF's rotation (deg) and translation (mm)
// errors and timing.
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "commands/frame_log.hpp"
#include "commands/live_source_options.hpp"
#include "commands/model_option.hpp"
#include "commands/params_option.hpp"
#include "commands/tool_setup.hpp"
#include "core/json_text.hpp"
#include "eval/track_report.hpp"
#include "eval/track_tally.hpp"
#include "json_output.hpp"
#include "pipeline/pipeline.hpp"
#include "pose/evaluation.hpp"
#include "pose/tracker.hpp"
#include "progress.hpp"

namespace tofnav::app::track_command {
namespace {

struct Options {
  std::string dir, model, report, calibration, params;
  JsonOutput json;
  std::vector<std::string> tools;
  std::string reference = "pelvic-drf";
  LiveSourceOptions live;
  ModelOptions model_options;
};

nlohmann::ordered_json pose_json(const Eigen::Isometry3d& pose) {
  return pipeline::row_major(pose);
}

/// One frame's JSON line.
nlohmann::ordered_json frame_line(const sensor::Frame& frame, const pipeline::FrameResult& f) {
  const pose::PoseResult& r = f.instrument;
  nlohmann::ordered_json line = {
      {"index", frame.index},
      {"t_ms", frame.t_ms},
      {"status", std::string(to_string(r.status))},
      {"impactor_to_camera", pose_json(r.model_to_camera)},
      {"axis_camera", {r.axis_camera.x(), r.axis_camera.y(), r.axis_camera.z()}},
      {"score", r.score},
      {"inlier_rms_mm", r.inlier_rms_mm},
      {"ms", r.ms},
      {"rejected", std::string(r.rejected)},
      {"confirmed", f.instrument_confirmed},
      {"reference_status", std::string(to_string(f.reference_status))},
      {"reference_to_camera", pose_json(f.reference_to_camera)},
      {"reference_fre_mm", f.reference_fre_mm},
      {"reference_markers", f.reference_markers}};
  line["impactor_to_reference"] =
      f.impactor_to_reference ? pose_json(*f.impactor_to_reference) : nlohmann::ordered_json();
  nlohmann::ordered_json tool_lines = nlohmann::ordered_json::object();
  for (const pipeline::ToolPose& t : f.tools) {
    tool_lines[t.name] = {{"status", std::string(to_string(t.status))},
                          {"to_camera", pose_json(t.to_camera)},
                          {"markers", t.markers_used},
                          {"fre_mm", t.fre_mm}};
  }
  line["tools"] = std::move(tool_lines);
  line["drf_ms"] = f.times.drf_ms;
  line["cloud_ms"] = f.times.cloud_ms;
  line["pose_ms"] = f.times.pose_ms;
  line["background_ms"] = f.times.background_ms;
  // The pipeline's checks of the instrument pose, when they ran (see pipeline::FrameResult).
  line["foreground_used"] = f.foreground_used;
  if (f.instrument_foreground_share) line["foreground_share"] = *f.instrument_foreground_share;
  if (f.instrument_flip_ratio) line["flip_ratio"] = *f.instrument_flip_ratio;
  return line;
}

/// Every frame of the recording through the pipeline: JSON lines, the tally, progress.
eval::TrackTally track_frames(const Options& o, sensor::FrameSource& source,
                              pipeline::Pipeline& pipe) {
  const sensor::SourceInfo& info = source.info();
  JsonWriter json(o.json);
  eval::TrackTally tally;
  Progress progress("track", info.frame_count.value_or(0));
  while (auto next = source.next()) {
    progress.update(tally.frames + tally.damaged + 1);
    if (!next->ok()) {
      ++tally.damaged;
      spdlog::warn("track: skipped a frame: {}", next->error());
      continue;
    }
    const sensor::Frame& frame = next->value();
    if (frame.depth.width != info.rig.depth.width || frame.depth.height != info.rig.depth.height) {
      throw CommandError{o.dir + ": frame " + std::to_string(frame.index) + ": depth image " +
                         std::to_string(frame.depth.width) + "x" +
                         std::to_string(frame.depth.height) + " differs from the camera's"};
    }
    const pipeline::FrameResult f = pipe.process(frame);
    log_frame_stages(f);
    ++tally.frames;
    if (json.enabled()) json.write(json_text(frame_line(frame, f)));
    eval::tally_frame(o.reference, frame, f, tally);
  }
  return tally;
}

/// The accuracy report against the truth (--report), written to its file.
void write_track_report(const Options& o, const std::vector<drf::MarkerGeometry>& tools,
                        const eval::TrackTally& tally, const pose::EvaluationReport& rep) {
  if (!tally.any_truth) {
    throw CommandError{o.dir + ": no ground truth for \"impactor\" in the recording; no report"};
  }
  const nlohmann::ordered_json report = eval::track_report_json(rep, tally, tools, o.reference);
  if (report.contains("reference_rotation_error_deg")) {
    spdlog::info(
        "track: reference {} tracking in {} frames, rotation RMS {:.3f} deg, translation RMS "
        "{:.3f} mm",
        o.reference, report["reference_tracking_frames"].get<int>(),
        report["reference_rotation_error_deg"]["rms"].get<double>(),
        report["reference_translation_error_mm"]["rms"].get<double>());
  }
  std::ofstream out(o.report);
  if (!out) throw CommandError{o.report + ": cannot open for writing"};
  out << json_text(report, 2) << '\n';
  spdlog::info(
      "track: recognition {:.4f}, false poses {:.4f}, axis RMS {:.3f} deg, centre RMS "
      "{:.3f} mm",
      rep.recognition_rate, rep.false_pose_rate, rep.axis_error_deg.rms, rep.position_error_mm.rms);
}

int run(const Options& o) {
  const std::unique_ptr<sensor::FrameSource> source = open_recording(o.dir, o.calibration, o.live);
  const sensor::SourceInfo& info = source->info();
  pipeline::PipelineConfig config;
  config.tools = load_tools(o.tools, {"pelvic-drf", "femoral-drf", "pointer"});
  config.reference = o.reference;
  // Without rim depth a centre lies its plate offset in front of the ring around its blob: the
  // tracker takes the reference's plate offset (CenterParams::fallback_offset).
  config.instrument = load_impactor_model(o.model, info, o.model_options);
  pipeline::PipelineParams params = pipeline_params_from(o.params);
  config.pose = std::move(params.pose);
  config.drf_anchor = params.drf_anchor;
  config.background = params.background;
  auto pipe = pipeline::Pipeline::create(info, std::move(config));
  if (!pipe) throw CommandError{pipe.error()};

  const eval::TrackTally tally = track_frames(o, *source, *pipe);
  const pose::EvaluationReport rep = tally.evaluation.report();
  spdlog::info("track: {} frames ({} damaged), {} verified, median {:.1f} ms/frame", tally.frames,
               tally.damaged, rep.verified, rep.ms_median);
  if (tally.frames == 0)
    throw CommandError{o.dir + ": no frame could be read (" + std::to_string(tally.damaged) +
                       " damaged)"};
  if (!o.report.empty()) write_track_report(o, pipe->config().tools, tally, rep);
  return 0;
}

const bool registered = register_command(
    {"track",
     "Track the cup impactor and the marker tools (DRF) in a recording (pose per frame, report vs "
     "truth)",
     40, [](CLI::App& cmd) {
       auto o = std::make_shared<Options>();
       cmd.add_option("DIR", o->dir, "Recording folder, or igtl://HOST:PORT?depth=NAME")
           ->required();
       cmd.add_option("--model", o->model,
                      "Impactor mesh (default: the recording's, else the built-in one)");
       add_model_options(cmd, o->model_options);
       add_json_options(cmd, o->json, "one JSON line per frame", true);
       cmd.add_option("--report", o->report, "Write the accuracy report (needs ground truth)");
       cmd.add_option("--tools", o->tools,
                      "Marker geometry files (JSON or Atracsys .ini); default the built-in "
                      "pelvic-drf, femoral-drf and pointer");
       cmd.add_option("--reference", o->reference, "Name of the reference DRF among the tools")
           ->capture_default_str();
       cmd.add_option("--calibration", o->calibration,
                      "Rig calibration JSON (tofnav calibrate rig/distance): replaces the "
                      "recording's rig and corrects every depth frame");
       add_params_option(cmd, o->params);
       add_live_source_options(cmd, o->live, true);
       return [o] { return run(*o); };
     }});

}  // namespace
}  // namespace tofnav::app::track_command
