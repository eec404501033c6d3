// `artefacts` (issue 23): what each ToF artefact costs the tracker. azure-nfov and pmd-224, the
// artefacts none / each alone / all, on the lab scene at 700 mm, the occlusion scene (30 %
// hidden, 700 mm) and the handheld scene; with all on also lab azure-nfov at 400 and 1000 mm
// (the acceptance distances). The thr scene's cup angles come from `tofnav navigate`
// (scripts/artefacts-table). --preset and --artefacts are not used: the experiment sweeps both.
// pmd-224 through the ToF distance correction (20-frame sweeps, artefacts none: a lab calibration).
#include <string>

#include "eval/experiment.hpp"

namespace tofnav::eval {
namespace {

JobSpec artefact_job(const ExperimentOptions& o, const std::string& preset,
                     const std::string& scene, double distance_mm, const std::string& artefacts,
                     int& k) {
  const std::string where = scene == "lab" ? "lab" + std::to_string(int(distance_mm)) : scene;
  JobSpec j = base_job(o, "artefacts", preset + "-" + where + "-" + artefacts, k++);
  j.preset = preset;
  j.scene = scene;
  j.distance_mm = distance_mm;
  j.artefacts = artefacts;
  if (scene == "occlusion") j.occlusion = 0.3;
  // pmd-224's systematic distance error (~11 mm at 700 mm) would swamp every artefact: its
  // frames go through the distance correction, as in docs/pose.md's pmd-224 figures.
  if (preset == "pmd-224") j.correction_frames = 20;
  return j;
}

std::vector<JobSpec> artefact_settings(const ExperimentOptions& o) {
  std::vector<JobSpec> jobs;
  int k = 0;
  for (const char* preset : {"azure-nfov", "pmd-224"})
    for (const char* scene : {"lab", "occlusion", "handheld"})
      for (const char* artefacts : {"none", "multipath", "materials", "motion", "ambient", "all"})
        jobs.push_back(artefact_job(o, preset, scene, 700, artefacts, k));
  for (double distance_mm : {400.0, 1000.0})
    jobs.push_back(artefact_job(o, "azure-nfov", "lab", distance_mm, "all", k));
  return jobs;
}

const bool registered = register_experiment(
    {"artefacts",
     "azure-nfov and pmd-224, each ToF artefact alone and all, on lab 700 mm, occlusion 30 %, "
     "handheld; all on at lab 400 and 1000 mm",
     "preset, scene, artefacts", true, artefact_settings, /*in_default_suite=*/false});

}  // namespace
}  // namespace tofnav::eval
