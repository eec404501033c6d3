// `sensor`: every sensor preset on the lab scene at 700 mm, then the default preset's depth
// resolution swept (x 0.35, 0.5, 0.75: the intrinsics scaled, the field of view kept): the
// thesis found that the number of points on the instrument drives its accuracy.
#include <cmath>
#include <string>

#include "eval/experiment.hpp"

namespace tofnav::eval {
namespace {

std::vector<JobSpec> sensor_settings(const ExperimentOptions& o) {
  std::vector<JobSpec> jobs;
  int k = 0;
  for (const char* preset : {"pmd-224", "kinect-v2", "azure-nfov"}) {
    JobSpec j = base_job(o, "sensor", preset, k++);
    j.preset = preset;
    jobs.push_back(std::move(j));
  }
  for (double scale : {0.35, 0.5, 0.75}) {
    const int percent = static_cast<int>(std::lround(scale * 100));
    JobSpec j = base_job(o, "sensor", o.preset + "-x" + std::to_string(percent), k++);
    j.resolution_scale = scale;
    jobs.push_back(std::move(j));
  }
  return jobs;
}

const bool registered = register_experiment(
    {"sensor", "every preset, then the preset's depth resolution scaled, lab scene at 700 mm",
     "sensor preset (-xN: depth image scaled to N %)", true, sensor_settings});

}  // namespace
}  // namespace tofnav::eval
