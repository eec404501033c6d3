#pragma once
// An experiment of `tofnav eval` (issue 25): a list of independent jobs, one per setting and
// seed, each a simulated recording (sim::SceneRequest and the job's own changes to the scene or
// sensor) tracked through the pipeline as `tofnav track --report` does. Experiments register
// themselves from their own files (experiments/<name>.cpp):
//
//   const bool registered = register_experiment({"distance", "...", "cup centre to camera (mm)",
//                                                false, distance_settings});

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace tofnav::eval {

/// The options every experiment takes (`tofnav eval EXPERIMENT [options]`).
struct ExperimentOptions {
  /// Runs per setting, seeds 1..seeds; unset: each experiment's Experiment::default_seeds.
  std::optional<int> seeds;
  int frames = 30;                    ///< frames per job (the lab scene: 3 blocks of 10 poses)
  std::string preset = "azure-nfov";  ///< sensor preset (the `sensor` experiment sweeps its own)
  std::string artefacts = "none";     ///< ToF artefacts (sim::parse_artefacts)
  int supersampling = 3;              ///< n x n sub-samples per ToF pixel
  std::filesystem::path data_dir;     ///< shared/data (pelvis atlas); empty = the simulator's
  /// How navigation jobs (`phantom`) register the pelvis: "pointer" (digitised in the thr
  /// workflow) or "plan" (the scene's exact landmarks).
  std::string landmarks = "pointer";
};

/// One job: one simulated recording, tracked, scored. Its folder is DIR/jobs/<id>/.
struct JobSpec {
  std::string id;          ///< "<experiment>-<setting>-s<seed>": unique in a plan, a folder name
  std::string experiment;  ///< the experiment it belongs to
  std::string setting;     ///< the setting's label ("600mm"); the seeds of a setting share it
  double x = 0;            ///< the setting's position on the plots' x axis
  std::string scene = "lab";
  std::string preset = "azure-nfov";
  double distance_mm = 700;  ///< cup centre to camera (lab, occlusion), handheld camera distance
  double occlusion = 0;      ///< fraction of the impactor hidden (occlusion scene)
  int frames = 10;
  std::uint64_t seed = 1;
  int supersampling = 3;
  std::string artefacts = "none";
  std::filesystem::path data_dir;
  /// Cup axis held at this angle from the line of sight (deg; lab scene), the azimuth turned
  /// per block of frames; negative = the scene's own orientations (15-70 deg).
  double view_angle_deg = -1;
  /// Depth image width and height x this, the intrinsics scaled with them (1 = the preset's).
  double resolution_scale = 1;
  /// Frames per sweep of the ToF distance calibration made first and applied to every depth
  /// frame (distance_correction.hpp); 0 = the raw depth.
  int correction_frames = 0;
  /// The cup axis turning at this speed, 40 deg from the line of sight (deg/s; lab scene);
  /// 0 = still in each block of frames.
  double turn_deg_s = 0;
  /// The pelvis atlas subject (atlas ID) of scenes with a pelvis (sim::SceneRequest).
  int atlas_subject = 2;
  /// Also run `tofnav navigate`'s workflow on the frames (pipeline::NavigationRun, journal in
  /// the job's folder): the cup angles' errors.
  bool navigate = false;
  /// A navigation job's registration: "plan" (the scene's landmarks registered as a plan, as
  /// `navigate --plan`) or "pointer" (digitised with the pointer in the scene's workflow).
  std::string landmarks = "plan";
  /// The real dataset of shared/data (folder name) this job measures instead of simulating
  /// (the `real` experiment, real_dataset.hpp); empty = a simulated job.
  std::string dataset;
};

struct Experiment {
  std::string name;
  std::string description;
  std::string x_label;       ///< the plots' x axis, with its unit
  bool categorical = false;  ///< settings are names, not values (x = their order)
  /// The settings, one job each without seed and id (plan() adds the seeds).
  std::function<std::vector<JobSpec>(const ExperimentOptions&)> settings;
  /// Part of `all`; an experiment too slow for the default suite's 30 minutes is run by name.
  bool in_default_suite = true;
  /// One job per setting and seed; false: deterministic settings, one job each (seed 1).
  bool seeded = true;
  /// Seeds per setting when --seeds is not given (phantom: 1, its jobs are the whole workflow).
  int default_seeds = 2;
};

bool register_experiment(Experiment experiment);
/// The experiment named `name`, or nullptr.
const Experiment* find_experiment(const std::string& name);
/// Every registered name, in the default suite's order.
std::vector<std::string> experiment_names();
/// The experiments of `all` (in_default_suite), in order.
std::vector<std::string> default_suite();

/// A job of `options` for `experiment` at `setting` / `x` (scene lab, options' preset etc.).
JobSpec base_job(const ExperimentOptions& options, const std::string& experiment,
                 const std::string& setting, double x);

/// `names` ("all" = every experiment), each setting once per seed, ids assigned; an error
/// names an unknown experiment.
Result<std::vector<JobSpec>> plan_jobs(const std::vector<std::string>& names,
                                       const ExperimentOptions& options);

}  // namespace tofnav::eval
