#include "eval/merge.hpp"

#include <map>

#include "eval/job_codec.hpp"
#include "pose/evaluation.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

/// The job's result, checked to be this plan's and this job's, with all its frames.
Result<JobResult> job_result(const Plan& plan, const JobSpec& job, const fs::path& dir) {
  const fs::path file = dir / "jobs" / job.id / "result.json";
  auto r = read_job_result(file);
  if (!r) return fail("job " + job.id + ": " + r.error());
  if (r->plan_id != plan.id)
    return fail("job " + job.id + ": " + file.string() + ": belongs to plan " + r->plan_id +
                ", not to this folder's plan " + plan.id);
  if (r->spec.id != job.id)
    return fail("job " + job.id + ": " + file.string() + ": is the result of job " + r->spec.id);
  const bool real = !job.dataset.empty();
  if (real && (!r->real || r->real->dataset != job.dataset))
    return fail("job " + job.id + ": " + file.string() + ": no figures of dataset " + job.dataset);
  const int planned = real ? 0 : job.frames;  // a real-dataset job has no frames
  if (static_cast<int>(r->frames.size()) != planned)
    return fail("job " + job.id + ": " + file.string() + ": " + std::to_string(r->frames.size()) +
                " frames, the plan has " + std::to_string(planned));
  if (job.navigate && !r->navigation)
    return fail("job " + job.id + ": " + file.string() + ": no navigation figures");
  return r;
}

/// The navigation figures of `results`, or nothing when none is a navigation job.
std::optional<NavigationStats> navigation_of(const std::vector<const JobResult*>& results) {
  std::vector<std::pair<std::string, const NavigationFigures*>> figures;
  for (const JobResult* r : results)
    if (r->navigation) figures.emplace_back(r->spec.id, &*r->navigation);
  if (figures.empty()) return std::nullopt;
  return navigation_stats(figures);
}

SettingStats setting_stats(const std::vector<const JobResult*>& results) {
  pose::PoseEvaluation evaluation;
  for (const JobResult* r : results) add_scores(r->frames, evaluation);
  const pose::EvaluationReport rep = evaluation.report();
  SettingStats s;
  s.setting = results.front()->spec.setting;
  s.x = results.front()->spec.x;
  s.jobs = static_cast<int>(results.size());
  s.frames = rep.frames;
  s.visible_frames = rep.visible_frames;
  s.verified = rep.verified;
  s.recognition_rate = rep.recognition_rate;
  s.false_pose_rate = rep.false_pose_rate;
  s.axis_deg = rep.axis_error_deg;
  s.centre_mm = rep.position_error_mm;
  s.ms_median = rep.ms_median;
  s.ms_p95 = rep.ms_p95;
  s.navigation = navigation_of(results);
  return s;
}

Result<ExperimentStats> experiment_stats(const std::string& name,
                                         const std::vector<JobResult>& results) {
  const Experiment* e = find_experiment(name);
  if (!e) return fail("plan: experiment '" + name + "' is not known to this tofnav");
  ExperimentStats out{e->name, e->description, e->x_label, e->categorical, {}, std::nullopt, {}};
  std::vector<std::string> order;
  std::map<std::string, std::vector<const JobResult*>> by_setting;
  std::vector<const JobResult*> all;
  for (const JobResult& r : results) {
    if (r.spec.experiment != name) continue;
    all.push_back(&r);
    if (!by_setting.count(r.spec.setting)) order.push_back(r.spec.setting);
    by_setting[r.spec.setting].push_back(&r);
  }
  for (const std::string& setting : order)
    out.settings.push_back(setting_stats(by_setting[setting]));
  out.navigation = navigation_of(all);
  for (const JobResult* r : all)
    if (r->real) out.real.push_back(*r->real);
  return out;
}

}  // namespace

Result<std::vector<ExperimentStats>> merge_results(const Plan& plan, const fs::path& dir) {
  std::vector<JobResult> results;
  for (const JobSpec& job : plan.jobs) {
    auto r = job_result(plan, job, dir);
    if (!r) return r.take_error();
    results.push_back(std::move(*r));
  }
  std::vector<ExperimentStats> out;
  for (const std::string& name : plan.experiments) {
    auto e = experiment_stats(name, results);
    if (!e) return e.take_error();
    out.push_back(std::move(*e));
  }
  return out;
}

}  // namespace tofnav::eval
