// `phantom`: the phantom study (thesis ch. 7.2), simulated: every pelvis atlas subject of the
// shared data (sim::SceneRequest::atlas_subject), the cup planned at RI 40 / RA 15 (right hip),
// navigated as `tofnav navigate` does; the final and navigation-phase cup-angle errors against
// the simulator's truth (navigation_job.hpp). `--landmarks pointer` (the default): the whole
// `thr` workflow, the pelvis registered by the pointer's pivot and landmarks (at least 560
// frames, its 18.6 s). `--landmarks plan`: the `phantom` scene, the navigation alone with the
// scene's exact landmarks as a plan (at least 60 frames, its 2 s).
#include <algorithm>
#include <cctype>
#include <string>

#include "eval/experiment.hpp"
#include "sim/simulator.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

/// The ID N of an atlas file named `RightHipN_cpd.vtk` (N of 1 to 3 digits), or -1.
int atlas_id(const std::string& file) {
  const std::string head = "RightHip", tail = "_cpd.vtk";
  if (file.size() <= head.size() + tail.size() || file.compare(0, head.size(), head) != 0 ||
      file.compare(file.size() - tail.size(), tail.size(), tail) != 0)
    return -1;
  const std::string digits = file.substr(head.size(), file.size() - head.size() - tail.size());
  if (digits.size() > 3) return -1;
  for (char c : digits)
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
  return std::stoi(digits);
}

/// The atlas IDs with a right hip bone in `data_dir`/pelvis-atlas-jhu, ascending; the IDs
/// shared/data holds when there are none (their jobs then fail naming the missing file).
std::vector<int> atlas_subjects(const fs::path& data_dir) {
  const fs::path right =
      (data_dir.empty() ? sim::default_data_dir() : data_dir) / "pelvis-atlas-jhu" / "right";
  std::vector<int> ids;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(right, ec)) {
    const int id = atlas_id(entry.path().filename().string());
    if (id >= 0) ids.push_back(id);
  }
  std::sort(ids.begin(), ids.end());
  if (ids.empty()) ids = {2, 3, 4, 5, 6, 8, 9, 10};
  return ids;
}

std::vector<JobSpec> phantom_settings(const ExperimentOptions& o) {
  std::vector<JobSpec> jobs;
  for (int id : atlas_subjects(o.data_dir)) {
    JobSpec j = base_job(o, "phantom", "subject-" + std::to_string(id), id);
    const bool pointer = o.landmarks == "pointer";
    j.scene = pointer ? "thr" : "phantom";
    j.atlas_subject = id;
    j.navigate = true;
    j.landmarks = o.landmarks;
    j.frames = std::max(o.frames, pointer ? 560 : 60);
    jobs.push_back(std::move(j));
  }
  return jobs;
}

const bool registered = register_experiment(
    {"phantom",
     "phantom study: every pelvis atlas subject, the thr workflow (landmarks by the pointer, or "
     "--landmarks plan), cup planned at RI 40 / RA 15",
     "pelvis atlas subject", true, phantom_settings, /*in_default_suite=*/true, /*seeded=*/true,
     /*default_seeds=*/1});

}  // namespace
}  // namespace tofnav::eval
