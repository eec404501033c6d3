// tofnav navigate DIR [--session FILE.db] [--side right|left] [--json | --json-out F] [--resume]
// The whole hip-navigation workflow on a recording: tool check (pointer pivot), landmark
// digitisation, cup angles per frame with status and age, final record, report; every step
// journaled in the session database as it happens (kill -9 safe, --resume continues).
#include "commands/navigate.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "commands/frame_log.hpp"
#include "commands/model_option.hpp"
#include "commands/params_option.hpp"
#include "commands/tool_setup.hpp"
#include "core/json_text.hpp"
#include "pipeline/frame_loop.hpp"
#include "pipeline/navigation_run.hpp"
#include "pipeline/pipeline.hpp"
#include "progress.hpp"

namespace tofnav::app {
namespace navigate_command {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string status_name(TrackStatus s) {
  return std::string(to_string(s));
}

}  // namespace
}  // namespace navigate_command

namespace fs = std::filesystem;
using nlohmann::json;

json simulation_metadata(const fs::path& dir) {
  const fs::path path = dir / "simulation.json";
  if (!fs::exists(path)) return json::object();
  std::ifstream in(path);
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    throw CommandError{path.string() + ": not valid JSON"};
  }
  const json meta = j.value("metadata", json::object());
  return meta.is_object() ? meta : json::object();
}

nlohmann::json cup_angles_json(const nav::CupAngles& a) {
  return {{"radiographic_inclination_deg", nav::degrees(a.radiographic_inclination)},
          {"radiographic_anteversion_deg", nav::degrees(a.radiographic_anteversion)},
          {"operative_inclination_deg", nav::degrees(a.operative_inclination)},
          {"operative_anteversion_deg", nav::degrees(a.operative_anteversion)},
          {"anatomical_inclination_deg", nav::degrees(a.anatomical_inclination)},
          {"anatomical_anteversion_deg", nav::degrees(a.anatomical_anteversion)}};
}

nlohmann::json navigation_frame_json(const pipeline::NavigationFrameReport& f) {
  using namespace navigate_command;
  json j = {{"index", f.index}, {"t_ms", f.t_ms}, {"phase", std::string(nav::to_string(f.phase))}};
  if (f.result) {
    j["reference_status"] = status_name(f.result->reference_status);
    j["impactor_status"] = status_name(f.result->instrument.status);
    j["ms"] = f.result->times.total_ms;
    const pipeline::StageTimes& times = f.result->times;
    j["stages_ms"] = {{"cloud", times.cloud_ms},
                      {"drf", times.drf_ms},
                      {"pose", times.pose_ms},
                      {"background", times.background_ms}};
    j["impactor_confirmed"] = f.result->instrument_confirmed;
    if (f.result->instrument.redetected) j["impactor_redetected"] = true;
    if (f.result->instrument_foreground_share) {
      j["impactor_foreground_share"] = *f.result->instrument_foreground_share;
    }
    if (f.result->instrument_axis_step_deg) {
      j["impactor_axis_step_deg"] = *f.result->instrument_axis_step_deg;
    }
    if (f.result->instrument_flip_ratio) {
      j["impactor_flip_ratio"] = *f.result->instrument_flip_ratio;
    }
    if (f.result->impactor_to_reference) {
      j["impactor_to_reference"] = pipeline::row_major(*f.result->impactor_to_reference);
    }
    if (f.result->truth) {
      const auto& objects = f.result->truth->objects;
      if (const auto it = objects.find("impactor"); it != objects.end()) {
        j["impactor_visible"] = it->second.visible_fraction;
        if (f.result->instrument.status != TrackStatus::lost) {
          const double c = f.result->instrument.axis_camera.normalized().dot(
              it->second.to_camera.linear().col(2).normalized());
          j["impactor_axis_error_deg"] = nav::degrees(std::acos(std::clamp(c, -1.0, 1.0)));
          j["impactor_position_error_mm"] = (f.result->instrument.model_to_camera.translation() -
                                             it->second.to_camera.translation())
                                                .norm();
        }
      }
    }
    json tools = json::object();
    for (const pipeline::ToolPose& t : f.result->tools) tools[t.name] = status_name(t.status);
    j["tools"] = tools;
    if (const auto& a = f.result->drf_anchor) {
      j["drf_anchor"] = {{"state", drf::to_string(a->state)},
                         {"checked", a->checked},
                         {"points", a->points},
                         {"shift_mm", a->shift_mm},
                         {"turn_deg", a->turn_deg},
                         {"frame_shift_mm", a->frame_shift_mm},
                         {"frame_turn_deg", a->frame_turn_deg}};
    }
  }
  j["registration"] = f.registration;
  if (!f.registration_reason.empty()) j["registration_reason"] = f.registration_reason;
  if (!f.events.empty()) j["events"] = f.events;
  if (f.display) {
    j["validity"] = std::string(nav::to_string(f.display->validity));
    if (!f.display->reason.empty()) j["reason"] = f.display->reason;
    j["age_ms"] = f.display->age_ms;
    if (f.display->reading) {
      j["angles"] = cup_angles_json(f.display->reading->angles);
      j["in_safe_zone"] = f.display->reading->in_safe_zone;
    }
  }
  if (f.truth) {
    j["truth"] = {
        {"radiographic_inclination_deg", nav::degrees(f.truth->radiographic_inclination)},
        {"radiographic_anteversion_deg", nav::degrees(f.truth->radiographic_anteversion)}};
  }
  if (f.seq > 0) j["seq"] = f.seq;
  if (!f.journal_error.empty()) j["journal_error"] = f.journal_error;
  if (!f.acks.empty()) {
    json acks = json::array();
    for (const auto& [seq, kind] : f.acks) acks.push_back({{"seq", seq}, {"kind", kind}});
    j["acks"] = acks;
  }
  return j;
}

namespace navigate_command {
namespace {

void print_frame_text(const pipeline::NavigationFrameReport& f) {
  if (!f.journal_error.empty()) {
    std::printf("frame %4d  %8.1f ms  journal error: %s\n", f.index, f.t_ms,
                f.journal_error.c_str());
  }
  for (const std::string& e : f.events) {
    std::printf("frame %4d  %8.1f ms  %s\n", f.index, f.t_ms, e.c_str());
  }
  if (f.display && f.index % 15 == 0) {
    std::printf("frame %4d  %8.1f ms  %-10s", f.index, f.t_ms,
                std::string(nav::to_string(f.display->validity)).c_str());
    if (f.display->reading) {
      const nav::CupAngles& a = f.display->reading->angles;
      std::printf("  RI %5.1f  RA %5.1f deg  (age %.0f ms)",
                  nav::degrees(a.radiographic_inclination),
                  nav::degrees(a.radiographic_anteversion), f.display->age_ms);
    }
    if (f.truth) {
      std::printf("  truth RI %5.1f  RA %5.1f", nav::degrees(f.truth->radiographic_inclination),
                  nav::degrees(f.truth->radiographic_anteversion));
    }
    if (!f.display->reason.empty()) std::printf("  (%s)", f.display->reason.c_str());
    std::printf("\n");
  }
  if (f.seq > 0 && !f.events.empty())
    std::printf("frame %4d  ack %lld\n", f.index, static_cast<long long>(f.seq));
}

}  // namespace
}  // namespace navigate_command

int run_navigate(const NavigateOptions& o) {
  require_session_for_live(o.dir, o.session);
  const std::unique_ptr<sensor::FrameSource> source = open_recording(o.dir, o.calibration, o.live);
  const json meta =
      is_live_source(o.dir) ? json::object() : simulation_metadata(std::filesystem::path(o.dir));
  return run_navigate(o, *source, meta);
}

NavigationSetup prepare_navigation(const NavigateOptions& o, const sensor::SourceInfo& info,
                                   const nlohmann::json& meta, bool detect_on_worker) {
  const fs::path dir = o.dir;
  require_session_for_live(o.dir, o.session);
  const fs::path session =
      o.session.empty() ? dir / "navigation" / "session.db" : fs::path(o.session);
  const fs::path report = o.report.empty() ? session.parent_path() / "report" : fs::path(o.report);
  if (!session.parent_path().empty()) fs::create_directories(session.parent_path());

  pipeline::NavigationRunOptions run;
  run.journal = session;
  run.report_dir = report;
  run.resume = o.resume;
  run.source = info.description;
  run.source_content = info.content_id;
  run.pointer = o.pointer;
  const std::string side = !o.side.empty() ? o.side : meta.value("side", std::string("right"));
  const auto hip = nav::hip_side_from(side);
  if (!hip) throw CommandError{"--side: '" + side + "' is neither right nor left"};
  run.setup.navigation.side = *hip;
  const json target = meta.value("target", json::object());
  run.setup.navigation.target.inclination = nav::radians(
      o.target_inclination.value_or(target.value("radiographic_inclination_deg", 40.0)));
  run.setup.navigation.target.anteversion = nav::radians(
      o.target_anteversion.value_or(target.value("radiographic_anteversion_deg", 15.0)));

  if (!o.plan.empty()) {
    auto plan = nav::read_plan(o.plan);
    if (!plan) throw CommandError{plan.error()};
    run.plan = *plan;
    if (plan->target && !o.target_inclination && !o.target_anteversion) {
      run.setup.navigation.target = *plan->target;
    }
  }

  pipeline::PipelineConfig config;
  config.tools = load_tools(o.tools, {o.reference, o.pointer});
  config.reference = o.reference;
  config.instrument = load_impactor_model(o.model, info, o.model_options);
  config.detect_on_worker = detect_on_worker;
  pipeline::PipelineParams params = pipeline_params_from(o.params);
  config.pose = std::move(params.pose);
  config.drf_anchor = params.drf_anchor;
  config.background = params.background;

  auto pipe = pipeline::Pipeline::create(info, std::move(config));
  if (!pipe) throw CommandError{pipe.error()};
  auto nav_run = pipeline::NavigationRun::start(run);
  if (!nav_run) throw CommandError{nav_run.error()};
  if (nav_run->session().resume_point().resumed) {
    spdlog::info("navigate: resumed session {} of {} in phase {}", nav_run->session().id(),
                 session.string(), nav::to_string(nav_run->session().phase()));
  }
  return NavigationSetup{std::move(*pipe), std::move(*nav_run), session, report, side};
}

void print_navigation_frame(const NavigateOptions& o, const pipeline::NavigationFrameReport& f) {
  if (o.json_writer && o.json_writer->enabled())
    o.json_writer->write(json_text(navigation_frame_json(f)));
  if (!o.json.to_stdout) {
    navigate_command::print_frame_text(f);
    std::fflush(stdout);
  }
}

int run_navigate(const NavigateOptions& o, sensor::FrameSource& source,
                 const nlohmann::json& meta) {
  NavigationSetup setup = prepare_navigation(o, source.info(), meta, false);
  pipeline::Pipeline& pipe = setup.pipeline;
  pipeline::NavigationRun& nav_run = setup.run;
  if (!o.quiet) {
    nav_run.on_frame(
        [&o](const pipeline::NavigationFrameReport& f) { print_navigation_frame(o, f); });
  }

  std::mutex errors_mutex;
  std::vector<std::pair<int, std::string>> errors;
  const auto start = std::chrono::steady_clock::now();
  Progress progress("navigate", source.info().frame_count.value_or(0));
  pipeline::LoopOptions loop;  // a replay: every frame, in order
  pipeline::run_frame_loop(
      source,
      [&](sensor::Frame&& frame, int) {
        {
          std::lock_guard lock(errors_mutex);
          for (const auto& [index, e] : errors) nav_run.frame_error(index, e);
          errors.clear();
        }
        const pipeline::FrameResult r = pipe.process(frame);
        log_frame_stages(r);
        nav_run.consume(r);
        progress.update(r.index + 1,
                        "phase " + std::string(nav::to_string(nav_run.session().phase())));
      },
      [&](int index, const std::string& message) {
        spdlog::warn("navigate: {}", message);
        std::lock_guard lock(errors_mutex);
        errors.emplace_back(index, message);
      },
      loop, nav_run.stop_flag());
  // The errors of the last frames, after which no frame came to flush them.
  for (const auto& [index, e] : errors) nav_run.frame_error(index, e);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  print_navigation_summary(o, setup, seconds, json());
  return 0;
}

void print_navigation_summary(const NavigateOptions& o, NavigationSetup& setup, double seconds,
                              const nlohmann::json& extra) {
  auto summary = setup.run.finish();
  if (!summary) throw CommandError{summary.error()};
  const std::string& side = setup.side;
  json out;
  const nav::CupAngles& a = summary->final->reading.angles;
  out["final"] = cup_angles_json(a);
  if (summary->final_truth) {
    const nav::CupAngles& t = *summary->final_truth;
    out["final_error_deg"] = {
        {"radiographic_inclination",
         nav::degrees(a.radiographic_inclination - t.radiographic_inclination)},
        {"radiographic_anteversion",
         nav::degrees(a.radiographic_anteversion - t.radiographic_anteversion)}};
    out["final_truth"] = cup_angles_json(t);
  }
  if (summary->navigation_errors) {
    const auto& e = *summary->navigation_errors;
    out["navigation_error_deg"] = {
        {"radiographic_inclination", {{"rms", e.inclination.rms}, {"max", e.inclination.max}}},
        {"radiographic_anteversion", {{"rms", e.anteversion.rms}, {"max", e.anteversion.max}}}};
  }
  out["navigation_frames"] = summary->navigation_frames;
  out["current_frames"] = summary->current_frames;
  if (summary->navigation_errors || summary->final_truth) {
    out["false_current_frames"] = summary->false_current_frames;
  }
  out["frames"] = summary->frames;
  out["session"] = summary->journal.string();
  out["session_id"] = summary->session_id;
  out["report"] = summary->report.string();
  out["seconds"] = seconds;
  if (extra.is_object()) {
    for (const auto& [key, value] : extra.items()) out[key] = value;
  }
  if (o.json_writer && o.json_writer->enabled()) o.json_writer->write(json_text(out));
  if (o.json.to_stdout) return;
  std::printf("\nfinal cup (%s hip): radiographic inclination %.2f deg, anteversion %.2f deg\n",
              side.c_str(), nav::degrees(a.radiographic_inclination),
              nav::degrees(a.radiographic_anteversion));
  std::printf("           operative %.2f / %.2f deg, anatomical %.2f / %.2f deg\n",
              nav::degrees(a.operative_inclination), nav::degrees(a.operative_anteversion),
              nav::degrees(a.anatomical_inclination), nav::degrees(a.anatomical_anteversion));
  if (summary->final_truth) {
    const nav::CupAngles& t = *summary->final_truth;
    std::printf(
        "truth      radiographic inclination %.2f deg, anteversion %.2f deg -> error "
        "%+.2f / %+.2f deg\n",
        nav::degrees(t.radiographic_inclination), nav::degrees(t.radiographic_anteversion),
        nav::degrees(a.radiographic_inclination - t.radiographic_inclination),
        nav::degrees(a.radiographic_anteversion - t.radiographic_anteversion));
  }
  if (summary->navigation_errors) {
    const auto& e = *summary->navigation_errors;
    std::printf(
        "navigation phase (%d current of %d frames): inclination error RMS %.2f max "
        "%.2f deg, anteversion RMS %.2f max %.2f deg\n",
        summary->current_frames, summary->navigation_frames, e.inclination.rms, e.inclination.max,
        e.anteversion.rms, e.anteversion.max);
  }
  if (summary->final_truth) {
    std::printf("current readings while the impactor was out of view (false poses): %d\n",
                summary->false_current_frames);
  }
  std::printf("session %s (id %lld)\nreport  %s\n", summary->journal.string().c_str(),
              static_cast<long long>(summary->session_id), summary->report.string().c_str());
  std::fflush(stdout);
}

namespace navigate_command {
namespace {

const bool registered = register_command(
    {"navigate", "Run the hip-navigation workflow on a recording (journaled session)", 40,
     [](CLI::App& cmd) {
       auto o = std::make_shared<NavigateOptions>();
       cmd.add_option("DIR", o->dir, "Recording folder, or igtl://HOST:PORT?depth=NAME")
           ->required();
       cmd.add_option("--session", o->session,
                      "Session journal (SQLite); default DIR/navigation/session.db");
       cmd.add_option("--report", o->report, "Report folder; default beside the journal");
       cmd.add_option("--side", o->side, "Operated hip: right or left (default: the recording's)");
       cmd.add_option("--target-inclination", o->target_inclination,
                      "Planned radiographic inclination, deg (default the recording's or 40)");
       cmd.add_option("--target-anteversion", o->target_anteversion,
                      "Planned radiographic anteversion, deg (default the recording's or 15)");
       cmd.add_option("--tools", o->tools,
                      "Marker geometry files (JSON or Atracsys .ini); default the built-in "
                      "pelvic-drf and pointer");
       cmd.add_option("--reference", o->reference, "Name of the pelvic DRF among the tools")
           ->capture_default_str();
       cmd.add_option("--pointer", o->pointer, "Name of the digitising pointer")
           ->capture_default_str();
       cmd.add_option("--plan", o->plan,
                      "Landmarks (DRF coordinates) from a plan JSON instead of digitising them "
                      "with the pointer");
       cmd.add_option("--model", o->model, "Impactor mesh (PLY/STL); default the recording's");
       add_model_options(cmd, o->model_options);
       cmd.add_option("--calibration", o->calibration,
                      "Rig calibration JSON (tofnav calibrate rig/distance): replaces the "
                      "recording's rig and corrects every depth frame");
       add_params_option(cmd, o->params);
       add_json_options(cmd, o->json,
                        "one object per frame; the last line is the final summary object");
       cmd.add_flag("--resume", o->resume, "Continue the journal's unfinished session");
       add_live_source_options(cmd, o->live, true);
       return [o] {
         o->json_writer = std::make_shared<JsonWriter>(o->json);
         return run_navigate(*o);
       };
     }});

}  // namespace
}  // namespace navigate_command
}  // namespace tofnav::app
