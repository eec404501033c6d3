#include "eval/experiment.hpp"

#include <algorithm>
#include <map>

#include "sim/artefacts.hpp"
#include "sim/tof_preset.hpp"

namespace tofnav::eval {
namespace {

std::vector<Experiment>& registry() {
  static std::vector<Experiment> experiments;
  return experiments;
}

/// The default suite's order: the thesis's chapter 6 order, then anything else by name.
int suite_rank(const std::string& name) {
  static const std::vector<std::string> order = {"distance", "occlusion", "orientation",
                                                 "motion",   "sensor",    "calibration",
                                                 "phantom",  "real",      "artefacts"};
  const auto it = std::find(order.begin(), order.end(), name);
  return static_cast<int>(it - order.begin());
}

}  // namespace

bool register_experiment(Experiment experiment) {
  registry().push_back(std::move(experiment));
  return true;
}

const Experiment* find_experiment(const std::string& name) {
  for (const Experiment& e : registry())
    if (e.name == name) return &e;
  return nullptr;
}

std::vector<std::string> experiment_names() {
  std::vector<std::string> names;
  for (const Experiment& e : registry()) names.push_back(e.name);
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return std::make_pair(suite_rank(a), a) < std::make_pair(suite_rank(b), b);
  });
  return names;
}

JobSpec base_job(const ExperimentOptions& options, const std::string& experiment,
                 const std::string& setting, double x) {
  JobSpec j;
  j.experiment = experiment;
  j.setting = setting;
  j.x = x;
  j.preset = options.preset;
  j.frames = options.frames;
  j.supersampling = options.supersampling;
  j.artefacts = options.artefacts;
  j.data_dir = options.data_dir;
  return j;
}

std::vector<std::string> default_suite() {
  std::vector<std::string> names;
  for (const std::string& n : experiment_names())
    if (find_experiment(n)->in_default_suite) names.push_back(n);
  return names;
}

Result<std::vector<JobSpec>> plan_jobs(const std::vector<std::string>& names,
                                       const ExperimentOptions& options) {
  if (options.seeds && *options.seeds < 1) return fail("--seeds must be at least 1");
  if (options.frames < 1) return fail("--frames must be at least 1");
  if (options.supersampling < 1 || options.supersampling > 16)
    return fail("--supersampling must be 1..16");
  if (auto a = sim::parse_artefacts(options.artefacts); !a)
    return fail("--artefacts: " + a.error());
  if (auto p = sim::preset(options.preset); !p) return fail("--preset: " + p.error());
  if (options.landmarks != "pointer" && options.landmarks != "plan")
    return fail("--landmarks: '" + options.landmarks + "' is neither pointer nor plan");
  std::vector<std::string> chosen = names;
  if (std::find(names.begin(), names.end(), "all") != names.end()) chosen = default_suite();
  std::vector<JobSpec> jobs;
  std::map<std::string, int> ids;
  for (const std::string& name : chosen) {
    const Experiment* e = find_experiment(name);
    if (!e) {
      std::string known;
      for (const std::string& n : experiment_names()) known += (known.empty() ? "" : ", ") + n;
      return fail("no experiment '" + name + "' (known: " + known + ", all)");
    }
    for (const JobSpec& setting : e->settings(options)) {
      const int seeds = e->seeded ? options.seeds.value_or(e->default_seeds) : 1;
      for (int seed = 1; seed <= seeds; ++seed) {
        JobSpec j = setting;
        j.seed = static_cast<std::uint64_t>(seed);
        j.id = e->name + "-" + j.setting + "-s" + std::to_string(seed);
        if (ids[j.id]++ > 0) return fail("experiment " + name + ": two jobs named " + j.id);
        jobs.push_back(std::move(j));
      }
    }
  }
  return jobs;
}

}  // namespace tofnav::eval
