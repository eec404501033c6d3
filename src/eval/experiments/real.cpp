// `real`: every real dataset of shared/data with a ground truth or a published reference, one
// job each (real_dataset.hpp; the datasets register from real/*.cpp): the figure tofnav's code
// gives today beside the reference, their difference and the tolerance of the dataset's test.
// Deterministic, so one job per dataset whatever --seeds says.
#include "eval/experiment.hpp"
#include "eval/real_dataset.hpp"

namespace tofnav::eval {
namespace {

std::vector<JobSpec> real_settings(const ExperimentOptions& o) {
  std::vector<JobSpec> jobs;
  for (const RealDataset* d : real_datasets()) {
    JobSpec j = base_job(o, "real", d->name, static_cast<double>(jobs.size()));
    j.scene = "real";
    j.dataset = d->name;
    j.frames = 1;
    jobs.push_back(std::move(j));
  }
  return jobs;
}

const bool registered = register_experiment(
    {"real",
     "real datasets of shared/data against their published references (milk, UWA rs1, OpenCV "
     "stereo, Azure Kinect ChArUco, PLUS landmark recording)",
     "dataset", true, real_settings, true, false});

}  // namespace
}  // namespace tofnav::eval
