#pragma once
// Drives a navigation Session (nav/session.hpp) from the pipeline's FrameResults, the way the
// OR workflow runs:
//
//   setup/tool check  every tool seen `tracking` at least once, the pointer tip calibrated by
//                     a pivoting motion found in the stream (a window of pointer poses whose
//                     pivot fit is ok and within SessionSetup::max_pivot_rms);
//   registration      the pointer tip (in DRF coordinates) digitises the landmarks in order,
//                     each over a still period; after the tool check the tip must first leave
//                     the pivot divot, so the divot never becomes a landmark; an implausible
//                     registration is refused (journaled) and digitisation starts again;
//   navigation        every frame: cup angles with validity and age, one acknowledged row;
//   final record      at the end of the stream, from the last display (which must be
//                     current), then the report.
//
// With ground truth in the frames (simulator: objects "impactor" and "pelvis", whose frame is
// the pelvic frame), each navigation frame also gets the true radiographic angles, and the
// summary gets the angle errors.
//
// Resume: the journal's session is reopened; the stream is replayed from its start to rebuild
// the trackers, and every step the journal already holds (tool check, captures, registration,
// measurements up to ResumePoint::last_frame) is skipped instead of journaled twice.

#include <atomic>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/result.hpp"
#include "core/stats.hpp"
#include "nav/plan_io.hpp"
#include "nav/session.hpp"
#include "nav/still_capture.hpp"
#include "pipeline/pipeline.hpp"

namespace tofnav::pipeline {

struct NavigationRunOptions {
  std::filesystem::path journal;     ///< SQLite session journal
  std::filesystem::path report_dir;  ///< where finish() writes the report
  bool resume = false;               ///< continue the journal's unfinished session
  nav::SessionSetup setup;           ///< side, target, checks (new sessions)
  std::string source;                ///< description journaled with a new session
  /// The source's sensor::SourceInfo::content_id: journaled with a new session; resume
  /// refuses a session journaled with another.
  std::string source_content;
  std::string pointer = "pointer";  ///< marker tool that digitises
  /// Landmarks imported from a plan (reference-frame coordinates) instead of digitised: no
  /// pointer is needed (setup.use_pointer is set false).
  std::optional<nav::Plan> plan;
  double pivot_window_ms = 2000;  ///< pointer poses of this long are fitted together
  int pivot_min_samples = 24;     ///< tracked poses in the window for a fit attempt
  nav::AcquisitionParams acquisition;
  nav::ReportOptions report;
};

/// What happened in one frame, for printing (JSON lines, console).
struct NavigationFrameReport {
  int index = 0;
  double t_ms = 0;
  nav::Phase phase = nav::Phase::setup;  ///< the session's phase after this frame
  std::vector<std::string> events;       ///< "tools_checked", "landmark_captured: asis_right", ...
  std::optional<nav::NavigationDisplay> display;  ///< in navigation
  std::int64_t seq = 0;  ///< last acknowledged row of this frame (0 = none journaled)
  /// Every row this frame journaled: sequence number and kind ("measurement" or the event).
  std::vector<std::pair<std::int64_t, std::string>> acks;
  std::optional<nav::CupAngles> truth;  ///< true angles of the impactor, when known
  /// The pelvic registration after this frame: "none" (not registered yet), "valid", or
  /// "invalid" (the DRF moved on the bone since: no cup angles until registered again).
  std::string registration = "none";
  std::string registration_reason;  ///< why it is invalid, for the surgeon
  const FrameResult* result = nullptr;
  /// Set in the frame whose journal write failed (`acks` lists what was journaled before the
  /// failure): the run has stopped (NavigationRun::error(), stop_flag()) and reports no further
  /// frames.
  std::string journal_error;
};

struct AngleErrors {
  ErrorStats inclination;  ///< |measured - true| radiographic inclination, degrees
  ErrorStats anteversion;  ///< |measured - true| radiographic anteversion, degrees
};

struct NavigationSummary {
  int frames = 0;
  std::optional<nav::FinalRecord> final;
  std::optional<nav::CupAngles> final_truth;
  /// Current displays in navigation while the impactor is in view (truth visible >= 0.2).
  std::optional<AngleErrors> navigation_errors;
  int navigation_frames = 0, current_frames = 0;
  /// With truth: current readings shown while the impactor was not in view (false poses).
  int false_current_frames = 0;
  std::filesystem::path journal, report;
  std::int64_t session_id = 0;
  bool resumed = false;
};

class NavigationRun final : public ResultSink {
 public:
  static Result<NavigationRun> start(const NavigationRunOptions& options);
  NavigationRun(NavigationRun&&) = default;

  void consume(const FrameResult& result) override;
  void frame_error(int index, const std::string& message) override;
  /// The first journal error (a run cannot go on without its journal).
  const std::optional<std::string>& error() const { return error_; }
  /// True from the first journal error on: pass it to run_frame_loop as its stop flag so that
  /// the stream ends at once.
  const std::atomic<bool>* stop_flag() const { return stop_.get(); }
  void on_frame(std::function<void(const NavigationFrameReport&)> callback) {
    on_frame_ = std::move(callback);
  }
  /// In navigation, before the frame's measurement is journaled: the report with its display
  /// and no acknowledgement yet (on_frame follows after the commit). For outputs that must not
  /// wait for the journal's fsync.
  void on_display(std::function<void(const NavigationFrameReport&)> callback) {
    on_display_ = std::move(callback);
  }
  /// At the end of the stream: final record, report, summary.
  Result<NavigationSummary> finish();
  const nav::Session& session() const { return session_; }
  /// What the surgeon must do next, in words ("touch the left ASIS with the pointer tip and
  /// hold it still"), from the workflow's stage and what it still waits for.
  std::string next_step() const;

 private:
  NavigationRun(nav::Session session, const NavigationRunOptions& options);
  enum class Stage { tools, digitise, navigate };
  void tool_check(const FrameResult& r, NavigationFrameReport& report);
  void digitise(const FrameResult& r, NavigationFrameReport& report);
  /// The plan's landmarks registered (once), navigation started.
  void register_from_plan(NavigationFrameReport& report);
  void navigate(const FrameResult& r, NavigationFrameReport& report);
  /// Notes an acknowledged step in the report, or keeps the journal's error.
  bool journal(const Result<std::int64_t>& r, NavigationFrameReport& report,
               const std::string& event);
  /// What the workflow still waits for (for the error when the stream ends early).
  std::string waiting_for() const;
  /// The DRF moved on the bone (FrameResult::drf_anchor): journaled; a registration (or the
  /// landmarks captured so far) no longer holds, the workflow goes back to digitising.
  void drf_moved(const FrameResult& r, NavigationFrameReport& report);
  /// Digitisation from the first landmark again (the pointer already out of the divot).
  void restart_digitising();

  nav::Session session_;
  NavigationRunOptions options_;
  std::optional<std::string> error_;
  std::unique_ptr<std::atomic<bool>> stop_ = std::make_unique<std::atomic<bool>>(false);
  Stage stage_ = Stage::tools;
  std::function<void(const NavigationFrameReport&)> on_frame_, on_display_;
  // Tool check.
  bool seen_reference_ = false, seen_impactor_ = false, seen_pointer_ = false;
  struct PointerSample {
    double t_ms = 0;
    Eigen::Isometry3d pointer_to_reference;
    // Camera-frame poses and covariances, for the tip's measurement uncertainty.
    Eigen::Isometry3d pointer_to_camera, reference_to_camera;
    drf::Matrix6d pointer_covariance, reference_covariance;
  };
  std::deque<PointerSample> pointer_poses_;
  long pointer_poses_added_ = 0;
  std::optional<nav::PivotCalibration> pivot_;
  // Digitisation.
  nav::LandmarkAcquisition acquisition_;
  bool left_divot_ = false;
  int captures_journaled_ = 0;  ///< resume: captures already in the journal
  int captures_seen_ = 0;
  /// Set when the DRF moved on the bone: why the registration no longer holds (cleared by the
  /// next registration).
  std::string registration_lost_;
  // Navigation.
  std::optional<int> resume_last_frame_;
  /// The true angles of the last kTruthFramesKept navigation frames, oldest first: enough to
  /// find the final reading's (a current reading is at most a few frames old).
  static constexpr std::size_t kTruthFramesKept = 512;
  std::deque<std::pair<int, nav::CupAngles>> recent_truth_;
  ErrorAccumulator ri_errors_, ra_errors_;  ///< |measured - true|, degrees (bounded memory)
  int frames_ = 0, navigation_frames_ = 0, current_frames_ = 0, false_current_frames_ = 0;
};

/// The true cup angles of a frame: the impactor's axis (+Z of its model) in the pelvic frame
/// of the truth object "pelvis"; nullopt without both objects.
std::optional<nav::CupAngles> true_cup_angles(const FrameResult& result);

}  // namespace tofnav::pipeline
