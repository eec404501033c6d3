// `phantom`: the phantom study (thesis ch. 7.2), simulated: every pelvis atlas subject of the
// shared data (sim::SceneRequest::atlas_subject), the `phantom` scene (the thr workflow's
// navigation: tool check, approach, adjust, hold; landmarks as a plan) with the cup planned
// at RI 40 / RA 15 (right hip), navigated as `tofnav navigate --plan` does; the final and
// navigation-phase cup-angle errors against the simulator's truth (navigation_job.hpp).
// At least 60 frames per job (the workflow's 2 s); --frames beyond that holds the cup longer.
#include <algorithm>
#include <regex>
#include <string>

#include "eval/experiment.hpp"
#include "sim/simulator.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

/// The atlas IDs with a right hip bone in `data_dir`/pelvis-atlas-jhu, ascending; the IDs
/// shared/data holds when there are none (their jobs then fail naming the missing file).
std::vector<int> atlas_subjects(const fs::path& data_dir) {
  const fs::path right =
      (data_dir.empty() ? sim::default_data_dir() : data_dir) / "pelvis-atlas-jhu" / "right";
  std::vector<int> ids;
  std::error_code ec;
  const std::regex name("RightHip([0-9]{1,3})_cpd\\.vtk");
  for (const auto& entry : fs::directory_iterator(right, ec)) {
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (std::regex_match(file, m, name)) ids.push_back(std::stoi(m[1]));
  }
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) ids = {2, 3, 4, 5, 6, 8, 9, 10};
  return ids;
}

std::vector<JobSpec> phantom_settings(const ExperimentOptions& o) {
  std::vector<JobSpec> jobs;
  for (int id : atlas_subjects(o.data_dir)) {
    JobSpec j = base_job(o, "phantom", "subject-" + std::to_string(id), id);
    j.scene = "phantom";
    j.atlas_subject = id;
    j.navigate = true;
    j.frames = std::max(o.frames, 60);
    jobs.push_back(std::move(j));
  }
  return jobs;
}

const bool registered = register_experiment(
    {"phantom",
     "phantom study: every pelvis atlas subject, the thr workflow's navigation (plan landmarks), "
     "cup planned at RI 40 / RA 15",
     "pelvis atlas subject", true, phantom_settings});

}  // namespace
}  // namespace tofnav::eval
