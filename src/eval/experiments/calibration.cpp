// `calibration`: the lab scene at 600 and 1000 mm with the raw depth and with the ToF distance
// correction a user fits first on the calibration scene (distance_correction.hpp, 20 frames
// per sweep): what the correction of the systematic distance error (wiggling, offset, trend)
// buys in cup centre and axis error.
#include <string>

#include "eval/experiment.hpp"

namespace tofnav::eval {
namespace {

std::vector<JobSpec> calibration_settings(const ExperimentOptions& o) {
  std::vector<JobSpec> jobs;
  int k = 0;
  for (int mm : {600, 1000}) {
    for (bool corrected : {false, true}) {
      const std::string name = std::to_string(mm) + "mm-" + (corrected ? "corrected" : "raw");
      JobSpec j = base_job(o, "calibration", name, k++);
      j.distance_mm = mm;
      j.correction_frames = corrected ? 20 : 0;
      jobs.push_back(std::move(j));
    }
  }
  return jobs;
}

const bool registered = register_experiment(
    {"calibration", "lab scene at 600 and 1000 mm, raw depth against distance-corrected depth",
     "cup distance, and the depth raw or distance-corrected", true, calibration_settings});

}  // namespace
}  // namespace tofnav::eval
