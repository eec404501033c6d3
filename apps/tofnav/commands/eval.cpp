// tofnav eval EXPERIMENT [--seeds N] [--frames N] [--preset P] [--artefacts ...] [--jobs N]
//                                                  -o DIR
// tofnav eval plan EXPERIMENT [options] -o DIR     DIR/plan.json, DIR/jobs.txt (a shell
//                                                  command per job), DIR/jobs/
// tofnav eval job DIR ID                           runs one job: DIR/jobs/ID/result.json
// tofnav eval merge DIR [-o OUT]                   tables, plots, report from the results
// The experiments of issue 25 (docs/eval.md). EXPERIMENT: a name, a comma list, or `all`.
// `tofnav eval EXPERIMENT` is plan + every job (--jobs at once, each `tofnav eval job` as
// jobs.txt runs it; or one after another in this process) + merge, so that its files are those
// a GNU parallel or Slurm run of jobs.txt followed by `eval merge` gives.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "command.hpp"
#include "eval/experiment.hpp"
#include "eval/job_codec.hpp"
#include "eval/job_run.hpp"
#include "eval/merge.hpp"
#include "eval/plan_io.hpp"
#include "eval/plots.hpp"
#include "eval/report_html.hpp"
#include "eval/tables.hpp"
#include "eval_children.hpp"
#include "progress.hpp"

namespace tofnav::app::eval_command {
namespace {

namespace fs = std::filesystem;

struct PlanOptions {
  std::string experiments;
  eval::ExperimentOptions options;
  std::string out;
  int jobs = 0;  ///< `eval` alone: jobs at once (child processes); 0 = the cores; 1 = in process
};

struct JobOptions {
  std::string dir, id;
};

struct MergeOptions {
  std::string dir, out;
};

template <class T>
T take(Result<T> r) {
  if (!r) throw CommandError{r.error()};
  return std::move(*r);
}

void check(const Status& s) {
  if (!s) throw CommandError{s.error()};
}

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> names;
  std::string name;
  for (char c : list + ",") {
    if (c != ',') {
      name += c;
    } else if (!name.empty()) {
      names.push_back(name);
      name.clear();
    }
  }
  return names;
}

eval::Plan write_plan(const PlanOptions& o) {
  const std::vector<std::string> names = split(o.experiments);
  std::vector<std::string> experiments = names;
  if (std::find(names.begin(), names.end(), "all") != names.end())
    experiments = eval::default_suite();
  eval::Plan plan = eval::make_plan(experiments, take(eval::plan_jobs(experiments, o.options)));
  check(eval::write_plan(plan, o.out, fs::read_symlink("/proc/self/exe")));
  spdlog::info("eval plan: {} jobs of {} in {}/jobs.txt", plan.jobs.size(), o.experiments, o.out);
  return plan;
}

/// Runs one job of the plan in `dir` into dir/jobs/<id>/result.json.
void run_one(const eval::Plan& plan, const eval::JobSpec& job, const fs::path& dir) {
  const fs::path folder = dir / "jobs" / job.id;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw CommandError{folder.string() + ": cannot create: " + ec.message()};
  eval::JobOutcome outcome = take(eval::run_job(job, nullptr, folder));
  const eval::JobResult result{plan.id,
                               job,
                               std::move(outcome.tally.scores),
                               std::move(outcome.report),
                               std::move(outcome.navigation),
                               std::move(outcome.real)};
  check(eval::write_job_result(result, folder / "result.json"));
}

/// Each real dataset's count of figures within their reference's tolerance, or its error.
void log_real(const eval::ExperimentStats& e) {
  for (const eval::RealFigures& f : e.real) {
    int within = 0;
    for (const eval::RealMeasure& m : f.measures) within += m.within();
    if (f.error.empty())
      spdlog::info("eval {} {}: {} of {} figures within the reference's tolerance", e.name,
                   f.dataset, within, f.measures.size());
    else
      spdlog::warn("eval {} {}: not measured: {}", e.name, f.dataset, f.error);
  }
}

void merge(const eval::Plan& plan, const fs::path& dir, const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw CommandError{out.string() + ": cannot create: " + ec.message()};
  const std::vector<eval::ExperimentStats> stats = take(eval::merge_results(plan, dir));
  check(eval::write_tables(stats, out));
  const eval::PlotOptions plots;
  check(eval::write_plots(stats, out, plots));
  check(eval::write_report(stats, plots.requirements, plan.id, out));
  for (const eval::ExperimentStats& e : stats) {
    log_real(e);
    if (!e.real.empty()) continue;  // real datasets have no pose statistics
    for (const eval::SettingStats& s : e.settings)
      spdlog::info("eval {} {}: recognition {:.3f}, axis RMS {:.3f} deg, centre RMS {:.3f} mm",
                   e.name, s.setting, s.recognition_rate, s.axis_deg.rms, s.centre_mm.rms);
  }
  spdlog::info("eval: wrote {}/report.html", out.string());
}

int run_all(const PlanOptions& o) {
  if (o.experiments.empty() || o.out.empty())
    throw CommandError{"give EXPERIMENT and -o DIR (or a subcommand: plan, job, merge)"};
  if (o.jobs < 0) throw CommandError{"--jobs must be 0 (the cores) or more"};
  const eval::Plan plan = write_plan(o);
  Progress progress("eval", static_cast<int>(plan.jobs.size()), 1);
  const int parallel =
      o.jobs > 0 ? o.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (parallel == 1) {
    for (std::size_t i = 0; i < plan.jobs.size(); ++i) {
      progress.update(static_cast<int>(i), plan.jobs[i].id);
      run_one(plan, plan.jobs[i], o.out);
    }
  } else {
    std::vector<std::string> ids;
    for (const eval::JobSpec& j : plan.jobs) ids.push_back(j.id);
    check(run_job_processes(
        fs::read_symlink("/proc/self/exe"), fs::absolute(o.out), ids, parallel,
        [&progress](int done, const std::string& id) { progress.update(done, id + " done"); }));
  }
  progress.update(static_cast<int>(plan.jobs.size()));
  merge(plan, o.out, o.out);
  return 0;
}

int run_job_command(const JobOptions& o) {
  const eval::Plan plan = take(eval::read_plan(o.dir));
  run_one(plan, take(eval::find_job(plan, o.id, o.dir)), o.dir);
  return 0;
}

int run_merge(const MergeOptions& o) {
  const eval::Plan plan = take(eval::read_plan(o.dir));
  merge(plan, o.dir, o.out.empty() ? o.dir : o.out);
  return 0;
}

/// `required` false on `tofnav eval` itself: a required positional there would take the
/// subcommands' names (CLI11 fills required positionals first); run_all checks instead.
void add_plan_options(CLI::App& cmd, PlanOptions& o, bool required) {
  std::string names;
  for (const std::string& name : eval::experiment_names()) names += name + ", ";
  CLI::Option* e = cmd.add_option("EXPERIMENT", o.experiments, names + "a comma list, or all");
  CLI::Option* out = cmd.add_option("-o,--out", o.out, "Output folder");
  if (required) e->required(), out->required();
  cmd.add_option("--seeds", o.options.seeds, "Runs per setting (seeds 1..N); default 2, phantom 1");
  cmd.add_option("--frames", o.options.frames, "Frames per job")->capture_default_str();
  cmd.add_option("--preset", o.options.preset, "Sensor preset: azure-nfov, kinect-v2, pmd-224")
      ->capture_default_str();
  cmd.add_option("--artefacts", o.options.artefacts,
                 "ToF artefacts: all, none, or a list of multipath,materials,motion,ambient")
      ->capture_default_str();
  cmd.add_option("--supersampling", o.options.supersampling, "n x n sub-samples per ToF pixel")
      ->capture_default_str();
  cmd.add_option("--data-dir", o.options.data_dir,
                 "shared/data folder (pelvis atlas, real datasets)");
  cmd.add_option("--landmarks", o.options.landmarks,
                 "phantom: pelvis registered by the pointer (thr workflow) or from a plan")
      ->check(CLI::IsMember({"pointer", "plan"}))
      ->capture_default_str();
}

const bool registered = register_command(
    {"eval", "Run the thesis's experiments (or plan them as jobs for GNU parallel / Slurm)", 45,
     [](CLI::App& cmd) {
       auto all = std::make_shared<PlanOptions>();
       add_plan_options(cmd, *all, false);
       cmd.add_option("--jobs", all->jobs,
                      "Jobs at once, each a `tofnav eval job` process (0 = the machine's cores, "
                      "1 = one after another in this process)")
           ->capture_default_str();
       auto plan = std::make_shared<PlanOptions>();
       CLI::App* p = cmd.add_subcommand("plan", "Write DIR/jobs.txt: one shell command per job");
       add_plan_options(*p, *plan, true);
       auto job = std::make_shared<JobOptions>();
       CLI::App* j = cmd.add_subcommand("job", "Run one job of a plan into DIR/jobs/ID/");
       j->add_option("DIR", job->dir, "Plan folder")->required();
       j->add_option("ID", job->id, "Job id (see DIR/plan.json)")->required();
       auto mo = std::make_shared<MergeOptions>();
       CLI::App* m = cmd.add_subcommand("merge", "Tables, plots and report from a plan's jobs");
       m->add_option("DIR", mo->dir, "Plan folder")->required();
       m->add_option("-o,--out", mo->out, "Output folder (default DIR)");
       return [=]() -> int {
         if (p->parsed()) return (write_plan(*plan), 0);
         if (j->parsed()) return run_job_command(*job);
         if (m->parsed()) return run_merge(*mo);
         return run_all(*all);
       };
     }});

}  // namespace
}  // namespace tofnav::app::eval_command
