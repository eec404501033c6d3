#pragma once
// A navigation session: the workflow state machine with every step journaled as it happens.
// This is what the pipeline drives. Each call returns once its row is committed; the returned
// sequence number is the acknowledgement (print it, show it: it survives kill -9).
//
//   auto s = Session::create("case.db", setup, "recording /data/thr-01");   // or resume()
//   s->check_tools(tool_check);                  // tool_check -> pelvic_registration
//   s->landmark_captured(c);                     // per digitised landmark (optional, journal)
//   s->register_pelvis(registration);            // refused (and journaled) when implausible
//   s->start_navigation();
//   for each frame: auto step = s->navigate(frame, extras);   // step->display, step->seq
//   s->record_final();                           // needs a current display
//   s->finish("out/report");                     // report -> session closed
//
// resume() reopens the last unfinished session of a journal, replays its events into a fresh
// workflow (same phase, registration, final record), shows the last reading as stale, and
// tells where to continue (resume_point().last_frame).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "core/result.hpp"
#include "nav/journal.hpp"
#include "nav/report.hpp"
#include "nav/workflow.hpp"

namespace tofnav::nav {

/// What the pipeline may add to a measurement row.
struct MeasurementExtras {
  std::optional<Eigen::Isometry3d> reference_to_camera;
  std::optional<Eigen::Isometry3d> impactor_to_camera;
  /// Ground truth radiographic angles (rad) when the source has it (simulator).
  std::optional<double> truth_inclination, truth_anteversion;
  std::string extra_json;  ///< any JSON object (stage timings, scores), or empty
};

struct NavigationStep {
  NavigationDisplay display;
  std::int64_t seq = 0;  ///< acknowledged sequence number (0 = nothing journaled: not navigating)
};

struct FinalStep {
  FinalRecord record;
  std::int64_t seq = 0;  ///< acknowledged sequence number of the final_recorded event
};

struct ResumePoint {
  bool resumed = false;
  std::int64_t last_seq = 0;
  std::int64_t measurements = 0;
  std::optional<int> last_frame;  ///< highest journaled frame: continue after it
  std::optional<double> last_t_ms;
  Phase phase = Phase::setup;
};

/// A session's source as journaled: the description, and the content id when there is one
/// ("recording /data/x [content 0123456789abcdef]").
std::string source_with_content(const std::string& description, const std::string& content_id);
/// The content id in a journaled source, or "".
std::string content_of_source(const std::string& source);

class Session {
 public:
  /// A new session in `journal` (the file is created if missing).
  static Result<Session> create(const std::filesystem::path& journal, const SessionSetup& setup,
                                const std::string& source);
  /// The last unfinished session in `journal`, or session `id`. With `content_id` (the
  /// source's sensor::SourceInfo::content_id) a session recorded from another source, or from
  /// one without a content id, is refused: the journal's frames would not be these.
  static Result<Session> resume(const std::filesystem::path& journal,
                                std::optional<std::int64_t> id = std::nullopt,
                                const std::string& content_id = "");

  Session(Session&&) = default;
  Session& operator=(Session&&) = default;

  std::int64_t id() const { return id_; }
  Phase phase() const { return workflow_.phase(); }
  const Workflow& workflow() const { return workflow_; }
  const ResumePoint& resume_point() const { return resume_; }
  const std::filesystem::path& journal_path() const { return journal_.path(); }
  const std::string& source() const { return source_; }

  Result<std::int64_t> check_tools(const ToolCheck& check);
  Result<std::int64_t> landmark_captured(const CapturedLandmark& captured);
  Result<std::int64_t> register_pelvis(const Registration& registration);
  Result<std::int64_t> start_navigation();
  /// One frame: the display and, in navigation, the acknowledged measurement row.
  /// `before_commit`, in navigation: the display, before its row is journaled (a live output
  /// that must not wait for the commit's fsync; it is not acknowledged yet).
  Result<NavigationStep> navigate(
      const NavigationFrame& frame, const MeasurementExtras& extras = {},
      const std::function<void(const NavigationDisplay&)>& before_commit = {});
  /// Resume: one frame that the journal already holds (replayed from the recording to rebuild
  /// the display); updates the workflow, journals nothing.
  NavigationDisplay replay_navigation(const NavigationFrame& frame) {
    return workflow_.navigate(frame);
  }
  Result<FinalStep> record_final();
  Result<std::int64_t> reopen_navigation();
  Result<std::int64_t> reregister();
  /// A free event (pipeline errors, operator notes); `detail_json` must be a JSON object.
  Result<std::int64_t> note(const std::string& kind, const std::string& detail_json,
                            std::optional<int> frame = std::nullopt,
                            std::optional<double> t_ms = std::nullopt);
  /// final_record -> report: writes the report into `report_dir`, journals it, closes the
  /// session.
  Result<ReportOutput> finish(const std::filesystem::path& report_dir,
                              const ReportOptions& options = {});
  /// Everything journaled so far.
  Result<SessionRecord> record() const;
  /// The frame being processed (index, capture time in ms): events journaled without a frame
  /// of their own (tools checked, registration, report) carry it.
  void at_frame(int frame, double t_ms) {
    current_frame_ = frame;
    current_t_ms_ = t_ms;
  }

 private:
  Session(Journal journal, std::int64_t id, std::string source)
      : journal_(std::move(journal)), id_(id), source_(std::move(source)) {}
  Result<std::int64_t> event(const std::string& kind, const std::string& detail,
                             std::optional<int> frame = std::nullopt,
                             std::optional<double> t_ms = std::nullopt);
  /// Journals a refusal and returns it as the error.
  Error refused(const std::string& kind, const std::string& message);

  Journal journal_;
  std::int64_t id_ = 0;
  std::string source_;
  Workflow workflow_;
  ResumePoint resume_;
  std::optional<int> current_frame_;
  std::optional<double> current_t_ms_;
};

}  // namespace tofnav::nav
