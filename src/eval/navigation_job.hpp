#pragma once
// A navigation job (JobSpec::navigate; the `phantom` experiment): its simulated frames through
// the pipeline as `tofnav navigate` runs them (the built-in pelvic-drf and pointer, pelvic-drf
// the reference, the built-in impactor model, default parameters), into
// pipeline::NavigationRun; its journal and report in FOLDER/navigation/. JobSpec::landmarks
// "plan": the scene's own landmarks (DRF coordinates) registered as the plan, as `navigate DIR
// --plan PLAN` (FOLDER/navigation/plan.json); "pointer": digitised by the scene's pointer, as
// `navigate DIR --side S --target-inclination I --target-anteversion A`, and the registration
// scored against the scene's landmarks. The final record and navigation-phase errors against
// the simulator's truth are navigate's summary; each frame is also scored as `tofnav track
// --report` scores it.

#include <filesystem>
#include <functional>
#include <string>

#include "core/result.hpp"
#include "eval/job_run.hpp"

namespace tofnav::eval {

/// The plan JSON (nav/plan_io.hpp) of a surgical scene's metadata (sim::SimulatedSource::
/// metadata_json): its side, target and landmarks_drf_mm. What `navigate --plan` takes.
Result<std::string> scene_plan_json(const std::string& metadata_json);

/// The job run into `folder` (its navigation/ subfolder is replaced).
Result<JobOutcome> run_navigation_job(const JobSpec& spec, const std::filesystem::path& folder,
                                      const std::function<void(int, int)>& progress);

}  // namespace tofnav::eval
