#include "eval/navigation_job.hpp"

#include <nlohmann/json.hpp>

#include "core/json_text.hpp"
#include "eval/track_report.hpp"
#include "nav/plan_io.hpp"
#include "pipeline/navigation_run.hpp"
#include "sensor/file_util.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The run's options as `navigate --plan` sets them for a simulated recording.
Result<pipeline::NavigationRunOptions> run_options(const JobSpec& spec, const json& meta,
                                                   const std::string& plan_text,
                                                   const sensor::SourceInfo& info,
                                                   const fs::path& dir) {
  pipeline::NavigationRunOptions run;
  run.journal = dir / "session.db";
  run.report_dir = dir / "report";
  run.source = info.description;
  run.source_content = info.content_id;
  run.pointer = "pointer";
  const auto side = nav::hip_side_from(meta.value("side", std::string("right")));
  if (!side) return fail("job " + spec.id + ": scene metadata: side is neither right nor left");
  run.setup.navigation.side = *side;
  auto plan = nav::parse_plan(plan_text, "job " + spec.id + " plan");
  if (!plan) return plan.take_error();
  if (plan->target) run.setup.navigation.target = *plan->target;
  run.plan = *plan;
  return run;
}

NavigationFigures figures(const Result<pipeline::NavigationSummary>& summary,
                          const nav::CupTarget& target) {
  NavigationFigures f;
  f.target_inclination_deg = nav::degrees(target.inclination);
  f.target_anteversion_deg = nav::degrees(target.anteversion);
  if (!summary) return (f.error = summary.error(), f);
  if (!summary->final || !summary->final_truth)
    return (f.error = "no final record with the cup's truth", f);
  const nav::CupAngles& a = summary->final->reading.angles;
  const nav::CupAngles& t = *summary->final_truth;
  f.final_inclination_deg = nav::degrees(a.radiographic_inclination);
  f.final_anteversion_deg = nav::degrees(a.radiographic_anteversion);
  f.true_inclination_deg = nav::degrees(t.radiographic_inclination);
  f.true_anteversion_deg = nav::degrees(t.radiographic_anteversion);
  if (const auto& e = summary->navigation_errors) {
    f.rms_inclination_deg = e->inclination.rms, f.max_inclination_deg = e->inclination.max;
    f.rms_anteversion_deg = e->anteversion.rms, f.max_anteversion_deg = e->anteversion.max;
  }
  f.navigation_frames = summary->navigation_frames;
  f.current_frames = summary->current_frames;
  f.false_current_frames = summary->false_current_frames;
  return f;
}

}  // namespace

Result<std::string> scene_plan_json(const std::string& metadata_json) {
  const json meta = json::parse(metadata_json, nullptr, false);
  if (meta.is_discarded() || !meta.is_object() || !meta.contains("landmarks_drf_mm"))
    return fail("scene metadata: no landmarks_drf_mm (not a surgical scene)");
  json plan = {{"frame", "reference"},
               {"units", "mm"},
               {"side", meta.value("side", std::string("right"))},
               {"landmarks", meta["landmarks_drf_mm"]}};
  if (meta.contains("target")) {
    const json& t = meta["target"];
    plan["target"] = {
        {"radiographic_inclination_deg", t.value("radiographic_inclination_deg", 40.0)},
        {"radiographic_anteversion_deg", t.value("radiographic_anteversion_deg", 15.0)}};
  }
  return json_text(plan, 2) + "\n";
}

Result<JobOutcome> run_navigation_job(const JobSpec& spec, const fs::path& folder,
                                      const std::function<void(int, int)>& progress) {
  if (folder.empty()) return fail("job " + spec.id + ": a navigation job needs its folder");
  auto simulated = job_source(spec);
  if (!simulated) return simulated.take_error();
  auto plan_text = scene_plan_json((*simulated)->metadata_json());
  if (!plan_text) return fail("job " + spec.id + ": " + plan_text.error());
  const json meta = json::parse((*simulated)->metadata_json());
  const fs::path dir = folder / "navigation";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) return fail(dir.string() + ": cannot create: " + ec.message());
  if (Status s = sensor::write_file_atomic(dir / "plan.json", *plan_text); !s)
    return s.take_error();
  sensor::FrameSource& source = **simulated;
  auto options = run_options(spec, meta, *plan_text, source.info(), dir);
  if (!options) return options.take_error();
  auto pipe = job_pipeline(source.info(), {"pelvic-drf", "pointer"});
  if (!pipe) return fail("job " + spec.id + ": " + pipe.error());
  auto run = pipeline::NavigationRun::start(*options);
  if (!run) return fail("job " + spec.id + ": " + run.error());
  // The first event that undid the registration, for the figures' error (a final record
  // missing because the DRF was taken to have moved on the bone says so).
  std::string undone;
  run->on_frame([&undone](const pipeline::NavigationFrameReport& f) {
    for (const std::string& e : f.events)
      if (undone.empty() && e.rfind("drf_moved", 0) == 0)
        undone = "frame " + std::to_string(f.index) + ": " + e;
  });
  JobOutcome out;
  while (auto next = source.next()) {
    if (!next->ok()) return fail("job " + spec.id + ": " + next->error());
    const pipeline::FrameResult f = pipe->process(next->value());
    ++out.tally.frames;
    tally_frame(pipe->config().reference, next->value(), f, out.tally);
    run->consume(f);
    if (run->error()) return fail("job " + spec.id + ": journal: " + *run->error());
    if (progress) progress(out.tally.frames, spec.frames);
  }
  out.navigation = figures(run->finish(), options->setup.navigation.target);
  if (!out.navigation->finished() && !undone.empty())
    out.navigation->error += " (registration undone at " + undone + ")";
  out.report = track_report_json(out.tally.evaluation.report(), out.tally, pipe->config().tools,
                                 pipe->config().reference);
  return out;
}

}  // namespace tofnav::eval
