#pragma once
// The merge step of `tofnav eval`: every job of a plan read back from DIR/jobs/<id>/result.json
// and the frames of each setting's jobs (its seeds) scored together by pose::PoseEvaluation,
// the scoring of `tofnav track --report`. A missing, damaged or foreign result is an error
// naming the job and its file.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/stats.hpp"
#include "eval/navigation_stats.hpp"
#include "eval/plan_io.hpp"
#include "eval/real_figures.hpp"

namespace tofnav::eval {

/// One setting of an experiment over all its jobs (ISO 5725: mean = trueness, SD = precision).
struct SettingStats {
  std::string setting;
  double x = 0;
  int jobs = 0, frames = 0, visible_frames = 0, verified = 0;
  double recognition_rate = 0, false_pose_rate = 0;
  ErrorStats axis_deg, centre_mm;             ///< over verified poses on visible frames
  double ms_median = 0, ms_p95 = 0;           ///< the tracker's time per frame
  std::optional<NavigationStats> navigation;  ///< navigation jobs (JobSpec::navigate)
};

struct ExperimentStats {
  std::string name, description, x_label;
  bool categorical = false;
  std::vector<SettingStats> settings;         ///< in the plan's order
  std::optional<NavigationStats> navigation;  ///< every navigation job of the experiment
  std::vector<RealFigures> real;  ///< the real-dataset jobs' figures, in the plan's order
};

/// The plan's experiments from its jobs' results in `dir`.
Result<std::vector<ExperimentStats>> merge_results(const Plan& plan,
                                                   const std::filesystem::path& dir);

}  // namespace tofnav::eval
