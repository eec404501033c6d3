#pragma once
// What a navigation job (JobSpec::navigate) measured: `tofnav navigate`'s final record and
// navigation-phase errors against the simulator's truth, under the same JSON names as the
// summary line of `tofnav navigate --json` ("final", "final_truth", "final_error_deg",
// "navigation_error_deg", ...), radiographic angles only; a pointer job (JobSpec::landmarks)
// also its registration's errors ("registration_error_mm"). In a job's result.json as
// "navigation".

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/result.hpp"

namespace tofnav::eval {

struct NavigationFigures {
  /// Empty when the workflow made its final record; else why not (then the angles are 0).
  std::string error;
  double target_inclination_deg = 0, target_anteversion_deg = 0;  ///< the plan
  double final_inclination_deg = 0, final_anteversion_deg = 0;    ///< navigated, final record
  double true_inclination_deg = 0, true_anteversion_deg = 0;      ///< the cup's truth then
  /// Over current displays of the navigation phase with the impactor in view: RMS and max of
  /// |navigated - true| (pipeline::NavigationSummary::navigation_errors).
  double rms_inclination_deg = 0, rms_anteversion_deg = 0;
  double max_inclination_deg = 0, max_anteversion_deg = 0;
  int navigation_frames = 0, current_frames = 0, false_current_frames = 0;
  std::string landmarks = "plan";  ///< how the pelvis was registered: plan or pointer
  /// Pointer jobs with a registration: the digitised landmarks' distances from the scene's
  /// truth (DRF frame; RMS and max over the four), and the pivot-calibrated tip's distance from
  /// the pointer's true tip (mm).
  std::optional<double> landmark_rms_mm, landmark_max_mm, tip_error_mm;

  bool finished() const { return error.empty(); }
  double inclination_error_deg() const { return final_inclination_deg - true_inclination_deg; }
  double anteversion_error_deg() const { return final_anteversion_deg - true_anteversion_deg; }
};

nlohmann::ordered_json navigation_json(const NavigationFigures& f);
/// `j` read back; `where` names it in errors ("result.json: navigation").
Result<NavigationFigures> parse_navigation(const nlohmann::json& j, const std::string& where);

}  // namespace tofnav::eval
