#pragma once
// The THR navigation workflow as a state machine:
//   setup -> tool_check -> pelvic_registration -> navigation -> final_record -> report
// with two ways back (navigation -> pelvic_registration to register again; final_record ->
// navigation to adjust the cup). Every transition checks its precondition and refuses with a
// message; navigation never starts without a valid registration. Pure logic: the caller
// journals (nav_io's Session does both).

#include <deque>
#include <optional>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "nav/landmark_checks.hpp"
#include "nav/navigator.hpp"
#include "nav/pivot.hpp"
#include "nav/registration.hpp"

namespace tofnav::nav {

enum class Phase { setup, tool_check, pelvic_registration, navigation, final_record, report };
std::string_view to_string(Phase phase);
std::optional<Phase> phase_from(std::string_view name);

struct SessionSetup {
  NavigationParams navigation;
  bool use_pointer = true;  ///< landmarks digitised with the pointer (else from a plan)
  /// mm, pointer tip calibration residual; a larger one is accepted when the tracked poses'
  /// own uncertainty explains it (nav::pivot_rejection).
  double max_pivot_rms = 1.0;
  LandmarkCheckParams checks;
};

/// What the tool check saw: every tool tracked at least once, the pointer tip calibrated.
struct ToolCheck {
  TrackStatus reference = TrackStatus::lost;
  TrackStatus impactor = TrackStatus::lost;
  std::optional<TrackStatus> pointer;
  std::optional<PivotCalibration> pivot;
};

struct FinalRecord {
  CupReading reading;
  double t_ms = 0.0;  ///< display time when recorded
};

class Workflow {
 public:
  Workflow() = default;

  Phase phase() const { return phase_; }
  const SessionSetup& setup() const { return setup_; }
  const std::optional<ToolCheck>& tool_check() const { return tools_; }
  const std::optional<Registration>& registration() const { return registration_; }
  const std::optional<FinalRecord>& final_record() const { return final_; }
  const std::optional<NavigationDisplay>& last_display() const { return last_display_; }
  const std::optional<CupNavigator>& navigator() const { return navigator_; }

  /// setup -> tool_check.
  Status begin(const SessionSetup& setup);
  /// tool_check -> pelvic_registration, when the DRF and the impactor are tracked and (with a
  /// pointer) the pointer is tracked and its pivot calibration is ok within max_pivot_rms.
  Status check_tools(const ToolCheck& check);
  /// In pelvic_registration: keeps a valid registration; refuses an invalid one, naming
  /// every error finding.
  Status register_pelvis(const Registration& registration);
  /// pelvic_registration -> navigation; refuses without a valid registration.
  Status start_navigation();
  /// One frame in navigation; outside navigation the display has validity `none` and says why.
  NavigationDisplay navigate(const NavigationFrame& frame);
  /// navigation -> final_record with the last display, which must be current: its reading
  /// fitted with the current readings before it while the cup was held still
  /// (NavigationParams::final_window_ms, final_still_deg).
  Result<FinalRecord> record_final();
  /// final_record -> navigation.
  Status reopen_navigation();
  /// navigation -> pelvic_registration (the old registration is dropped).
  Status reregister();
  /// final_record -> report.
  Status report_written();

  /// For a resumed session: the reading shown (as stale) until tracking resumes.
  void restore_last_reading(const CupReading& reading);
  /// For a resumed session: navigation -> final_record with a journaled record.
  Status restore_final(const FinalRecord& record);

 private:
  Status require(Phase phase, std::string_view action) const;

  Phase phase_ = Phase::setup;
  SessionSetup setup_;
  std::optional<ToolCheck> tools_;
  std::optional<Registration> registration_;
  std::optional<CupNavigator> navigator_;
  std::optional<NavigationDisplay> last_display_;
  std::optional<FinalRecord> final_;
  /// The current readings of the last final_window_ms, oldest first.
  std::deque<CupReading> recent_current_;
};

}  // namespace tofnav::nav
