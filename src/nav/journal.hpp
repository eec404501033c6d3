#pragma once
// The session journal: an SQLite database in WAL mode with synchronous=FULL, one row per
// measurement and per event, each committed on its own as it happens. A row is acknowledged
// when append_*() returns its sequence number: the commit has returned, so the row survives a
// kill -9 of the process (and, with synchronous=FULL, a power loss) at any later moment.
//
// Tables (schema version 1, PRAGMA user_version; PRAGMA application_id 'tfnj'):
//   sessions(id, created_utc, source, setup, finished_utc)
//   events(session_id, seq, wall_utc, t_ms, frame, kind, phase, detail)
//   measurements(session_id, seq, frame, t_ms, validity, reason, impactor_status,
//                impactor_t_ms, reference_status, reference_t_ms, shown_frame, age_ms,
//                impactor_to_reference, reference_to_camera, impactor_to_camera,
//                axis_r, axis_a, axis_s, centre_r, centre_a, centre_s,
//                ri_deg, ra_deg, oi_deg, oa_deg, ai_deg, aa_deg, in_safe_zone,
//                truth_ri_deg, truth_ra_deg, extra)
// `seq` counts events and measurements of a session together, from 1, in commit order. Poses
// are JSON arrays of 16 numbers (row-major). A writer holds the database exclusively (a second
// writer gets a "locked" error); a reader may open it when no writer runs.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"

struct sqlite3;

namespace tofnav::nav {

constexpr int kJournalSchemaVersion = 1;

using Pose16 = std::array<double, 16>;

struct EventRow {
  std::int64_t seq = 0;  ///< set by the journal
  std::string wall_utc;  ///< set by the journal (ISO 8601, UTC)
  std::optional<double> t_ms;
  std::optional<int> frame;
  std::string kind;           ///< "session_created", "tools_checked", "registration", ...
  std::string phase;          ///< workflow phase after the event
  std::string detail = "{}";  ///< JSON object
};

struct MeasurementRow {
  std::int64_t seq = 0;  ///< set by the journal
  int frame = 0;
  double t_ms = 0.0;
  std::string validity;  ///< of the display: current, stale, unverified, lost, none
  std::string reason;
  std::string impactor_status, reference_status;
  double impactor_t_ms = 0.0, reference_t_ms = 0.0;
  std::optional<int> shown_frame;  ///< frame of the reading the display shows
  std::optional<double> age_ms;    ///< its age
  std::optional<Pose16> impactor_to_reference, reference_to_camera, impactor_to_camera;
  /// This frame's own measurement (when both poses were verified).
  std::optional<std::array<double, 3>> axis, centre;  ///< pelvic frame (R, A, S)
  std::optional<std::array<double, 6>> angles_deg;    ///< RI, RA, OI, OA, AI, AA
  std::optional<bool> in_safe_zone;
  std::optional<double> truth_ri_deg, truth_ra_deg;
  std::string extra;  ///< JSON object or empty
};

struct SessionInfo {
  std::int64_t id = 0;
  std::string created_utc;
  std::string source;
  std::string setup;  ///< JSON
  std::optional<std::string> finished_utc;
};

struct SessionRecord {
  SessionInfo info;
  std::vector<EventRow> events;              ///< in seq order
  std::vector<MeasurementRow> measurements;  ///< in seq order
};

/// Now as the journal writes times: ISO 8601 UTC with milliseconds ("2026-12-24T07:30:00.123Z").
std::string journal_utc_now();

class Journal {
 public:
  enum class Mode {
    write,  ///< create the file and schema if needed; exclusive until closed
    read,   ///< an existing journal; nothing is written
  };

  static Result<Journal> open(const std::filesystem::path& path, Mode mode);

  Journal(Journal&&) noexcept;
  Journal& operator=(Journal&&) noexcept;
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  ~Journal();

  const std::filesystem::path& path() const { return path_; }

  Result<std::int64_t> create_session(const std::string& source, const std::string& setup_json);
  Result<std::vector<SessionInfo>> sessions() const;
  /// Both return the acknowledged sequence number.
  Result<std::int64_t> append_event(std::int64_t session, const EventRow& row);
  Result<std::int64_t> append_measurement(std::int64_t session, const MeasurementRow& row);
  /// Marks the session finished at `finished_utc` (ISO 8601, UTC; default now).
  Status finish_session(std::int64_t session, const std::string& finished_utc = journal_utc_now());
  Result<SessionRecord> read_session(std::int64_t session) const;

 private:
  Journal() = default;
  Result<std::int64_t> next_seq(std::int64_t session);
  // read_session's three queries, each filling its part of `record`.
  Status read_info(std::int64_t session, SessionRecord& record) const;
  Status read_events(std::int64_t session, SessionRecord& record) const;
  Status read_measurements(std::int64_t session, SessionRecord& record) const;
  std::string where(const std::string& what) const;

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
  Mode mode_ = Mode::read;
  std::int64_t seq_session_ = -1;
  std::int64_t last_seq_ = 0;
};

}  // namespace tofnav::nav
