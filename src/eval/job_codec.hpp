#pragma once
// The files of an eval plan's jobs: a job's spec as JSON (in plan.json) and a job's result,
// DIR/jobs/<id>/result.json:
//
//   {"format": "tofnav-eval-job", "version": 1, "plan": "<plan id>", "job": {spec},
//    "frames": [{"index", "status", "estimate": [16], "truth": [16] | null,
//                "visible_fraction", "ms"}, ...],
//    "report": {what `tofnav track --report` writes for the job's recording},
//    "navigation": {navigation_figures.hpp},      (navigation jobs only)
//    "real": {real_figures.hpp}}                  (real-dataset jobs only: no frames)
//
// Poses row-major (the recording format's convention); numbers written so that they read back
// to the same doubles. Parse errors name the file, the JSON field and the problem.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/result.hpp"
#include "eval/experiment.hpp"
#include "eval/navigation_figures.hpp"
#include "eval/real_figures.hpp"
#include "eval/track_tally.hpp"

namespace tofnav::eval {

nlohmann::ordered_json job_spec_json(const JobSpec& spec);
/// `j` read as a spec; `where` names it in errors ("plan.json: jobs[3]").
Result<JobSpec> parse_job_spec(const nlohmann::json& j, const std::string& where);

struct JobResult {
  std::string plan_id;
  JobSpec spec;
  std::vector<FrameScore> frames;
  nlohmann::ordered_json report;
  std::optional<NavigationFigures> navigation;  ///< JobSpec::navigate jobs
  std::optional<RealFigures> real;              ///< JobSpec::dataset jobs (no frames)
};

std::string job_result_json(const JobResult& result);
/// Parses a result file's text; `origin` (its path) names it in errors.
Result<JobResult> parse_job_result(std::string_view text, const std::string& origin);
/// Reads and parses `path`.
Result<JobResult> read_job_result(const std::filesystem::path& path);
/// Writes `result` to `path` through a temporary file renamed into place (a job killed while
/// writing leaves no truncated result.json).
Status write_job_result(const JobResult& result, const std::filesystem::path& path);

}  // namespace tofnav::eval
