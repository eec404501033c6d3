#include "eval/navigation_job.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <nlohmann/json.hpp>

#include "core/json_text.hpp"
#include "eval/track_report.hpp"
#include "nav/pelvic_frame.hpp"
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
  if (spec.landmarks == "plan") run.plan = *plan;  // else the pointer digitises them
  return run;
}

/// A pointer job's registration against the truth: the digitised landmarks' distances from
/// the scene's (metadata landmarks_drf_mm, DRF frame) and the calibrated tip's from `tip`.
void registration_errors(const pipeline::NavigationRun& run, const json& meta,
                         const std::optional<Eigen::Vector3d>& tip, NavigationFigures& f) {
  const nav::Workflow& workflow = run.session().workflow();
  if (const auto& check = workflow.tool_check(); check && check->pivot && tip)
    f.tip_error_mm = (check->pivot->tip_in_marker - *tip).norm();
  const auto& reg = workflow.registration();
  if (!reg || !meta.contains("landmarks_drf_mm")) return;
  double sum_sq = 0, max = 0;
  int n = 0;
  for (const auto& [name, v] : meta["landmarks_drf_mm"].items()) {
    const auto landmark = nav::landmark_from_name(name);
    const auto measured = landmark ? reg->landmarks.get(*landmark) : std::nullopt;
    if (!measured || !v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
      continue;
    const Eigen::Vector3d truth(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    const double d = (*measured - truth).norm();
    sum_sq += d * d, max = std::max(max, d), ++n;
  }
  if (n == 0) return;
  f.landmark_rms_mm = std::sqrt(sum_sq / n);
  f.landmark_max_mm = max;
}

/// The true tip of the tool named `name` among `tools`, if it has one.
std::optional<Eigen::Vector3d> true_tip(const std::vector<drf::MarkerGeometry>& tools,
                                        const std::string& name) {
  for (const drf::MarkerGeometry& g : tools)
    if (g.name == name) return g.tip;
  return std::nullopt;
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
  if (spec.landmarks == "plan")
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
  out.navigation->landmarks = spec.landmarks;
  if (spec.landmarks == "pointer")  // the registration outlives the final record
    registration_errors(*run, meta, true_tip(pipe->config().tools, options->pointer),
                        *out.navigation);
  if (!out.navigation->finished() && !undone.empty())
    out.navigation->error += " (registration undone at " + undone + ")";
  out.report = track_report_json(out.tally.evaluation.report(), out.tally, pipe->config().tools,
                                 pipe->config().reference);
  return out;
}

}  // namespace tofnav::eval
