// A session killed with SIGKILL at random moments loses nothing that was acknowledged, and
// resuming completes it. The writer (journal_writer.cpp) prints each row's sequence number
// after its commit returned; this test kills it at random moments, checks every printed row is
// in the journal with the right content, resumes, and finally lets a run complete.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "nav/journal.hpp"
#include "nav/journal_writer_poses.hpp"
#include "nav/kill_harness.hpp"
#include "support/data.hpp"

namespace tofnav::nav {
namespace {

constexpr int kFrames = 700;
constexpr int kTrials = 10;
#ifdef TOFNAV_TSAN
constexpr int kLatestKillMs = 3000;  // the writer starts in about a second under ThreadSanitizer
#else
constexpr int kLatestKillMs = 700;
#endif

struct Acks {
  std::map<std::int64_t, int> measurements;    // seq -> frame
  std::map<std::int64_t, std::string> events;  // seq -> kind
  bool done = false;
};

void parse(const tofnav::test::ChildRun& run, Acks& acks) {
  for (const std::string& line : run.lines) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "m") {
      std::int64_t seq;
      int frame;
      in >> seq >> frame;
      acks.measurements[seq] = frame;
    } else if (tag == "e") {
      std::int64_t seq;
      std::string kind;
      in >> seq >> kind;
      acks.events[seq] = kind;
    } else if (tag == "done") {
      acks.done = true;
    }
  }
}

/// Every acknowledged row is in the journal with the values the writer computed; frames are
/// journaled once each, in order, with no gap. Returns the number of journaled frames.
int check_journal(const std::filesystem::path& db, const Acks& acks) {
  Result<Journal> j = Journal::open(db, Journal::Mode::read);
  if (acks.measurements.empty() && acks.events.empty() && !j.ok()) return 0;  // killed at birth
  EXPECT_TRUE(j.ok()) << j.error();
  if (!j) return 0;
  Result<std::vector<SessionInfo>> sessions = j->sessions();
  EXPECT_TRUE(sessions.ok()) << sessions.error();
  if (!sessions || sessions->empty()) {
    EXPECT_TRUE(acks.measurements.empty() && acks.events.empty());
    return 0;
  }
  EXPECT_EQ(sessions->size(), 1u) << "a resumed run must not start a second session";
  Result<SessionRecord> rec = j->read_session(sessions->front().id);
  EXPECT_TRUE(rec.ok()) << rec.error();
  if (!rec) return 0;
  std::map<std::int64_t, const MeasurementRow*> by_seq;
  for (const MeasurementRow& m : rec->measurements) by_seq[m.seq] = &m;
  std::map<std::int64_t, const EventRow*> events;
  for (const EventRow& e : rec->events) events[e.seq] = &e;
  for (const auto& [seq, frame] : acks.measurements) {
    const auto it = by_seq.find(seq);
    EXPECT_NE(it, by_seq.end()) << "acknowledged measurement seq " << seq << " (frame " << frame
                                << ") is missing";
    if (it == by_seq.end()) continue;
    EXPECT_EQ(it->second->frame, frame);
  }
  for (const auto& [seq, kind] : acks.events) {
    const auto it = events.find(seq);
    EXPECT_NE(it, events.end()) << "acknowledged event seq " << seq << " (" << kind
                                << ") is missing";
    if (it != events.end()) {
      EXPECT_EQ(it->second->kind, kind);
    }
  }
  // Content and continuity of everything journaled (acknowledged or not).
  int expected = 0;
  for (const MeasurementRow& m : rec->measurements) {
    EXPECT_EQ(m.frame, expected) << "frames must be journaled once each, in order";
    expected = m.frame + 1;
    EXPECT_NEAR(*m.truth_ri_deg, degrees(writer::inclination(m.frame)), 1e-9);
    if (writer::lost(m.frame, kFrames)) {
      EXPECT_EQ(m.validity, "lost");
      EXPECT_FALSE(m.angles_deg);
    } else {
      EXPECT_EQ(m.validity, "current") << m.frame << ": " << m.reason;
      EXPECT_TRUE(m.angles_deg);
      if (m.angles_deg) {
        EXPECT_NEAR((*m.angles_deg)[0], degrees(writer::inclination(m.frame)), 1e-9);
        EXPECT_NEAR((*m.angles_deg)[1], degrees(writer::anteversion(m.frame)), 1e-9);
      }
    }
  }
  return expected;
}

/// The finished session of a round: one session, every frame once, one final record, a report.
/// `kills`: the round's kills; `kills_acknowledged`: those after a row was acknowledged (the
/// session existed then, so the next run resumed it).
void check_completed(const std::filesystem::path& db, const std::filesystem::path& report,
                     const Acks& acks, int kills, int kills_acknowledged) {
  EXPECT_TRUE(acks.done);
  EXPECT_EQ(check_journal(db, acks), kFrames);
  Result<Journal> j = Journal::open(db, Journal::Mode::read);
  ASSERT_TRUE(j.ok()) << j.error();
  const auto sessions = j->sessions();
  ASSERT_TRUE(sessions.ok());
  ASSERT_EQ(sessions->size(), 1u);
  EXPECT_TRUE(sessions->front().finished_utc.has_value());
  const auto rec = j->read_session(sessions->front().id);
  ASSERT_TRUE(rec.ok());
  const auto resumed = std::count_if(rec->events.begin(), rec->events.end(),
                                     [](const EventRow& e) { return e.kind == "resumed"; });
  const auto finals = std::count_if(rec->events.begin(), rec->events.end(),
                                    [](const EventRow& e) { return e.kind == "final_recorded"; });
  EXPECT_LE(resumed, kills);
  EXPECT_GE(resumed, kills_acknowledged > 0 ? 1 : 0);
  EXPECT_EQ(finals, 1);
  EXPECT_TRUE(std::filesystem::exists(report / "report.html"));
  std::printf(
      "%s: finished after %d kills and %lld resumes, %zu acknowledged measurements, all "
      "present\n",
      db.filename().c_str(), kills, static_cast<long long>(resumed), acks.measurements.size());
}

TEST(JournalKill, AcknowledgedRowsSurviveSigkillAndResumeCompletesTheSession) {
  const std::filesystem::path dir = tofnav::test::scratch_dir("kill");
  const std::string writer = std::string(TOFNAV_BINARY_DIR) + "/tests/nav/nav_journal_writer";
  ASSERT_TRUE(std::filesystem::exists(writer)) << writer;
  std::mt19937 rng(20240611u);
  std::uniform_int_distribution<int> when_ms(10, kLatestKillMs);
  // Ten SIGKILLs that land while the writer runs. A run that finishes before its kill moment
  // completes the session; the next runs then start a new journal (a new round).
  // A kill before the first acknowledgement may land before the session exists (a slow start:
  // ThreadSanitizer's takes most of a second); the next run then starts it instead of resuming.
  int round = 0, kills = 0, round_kills = 0, round_kills_acknowledged = 0, runs = 0;
  Acks acks;
  auto db = [&] { return dir / ("session-" + std::to_string(round) + ".db"); };
  auto report = [&] { return dir / ("report-" + std::to_string(round)); };
  auto argv = [&] {
    return std::vector<std::string>{writer, db().string(), std::to_string(kFrames), "1",
                                    report().string()};
  };
  while (kills < kTrials && runs < 4 * kTrials) {
    // The very first kill lands while the journal is being created.
    const int after = runs++ == 0 ? 2 : when_ms(rng);
    const tofnav::test::ChildRun run =
        tofnav::test::run_child(argv(), std::chrono::milliseconds(after));
    EXPECT_TRUE(run.killed || run.exit_code == 0) << run.err;
    const std::size_t before = acks.measurements.size();
    parse(run, acks);
    const int journaled = check_journal(db(), acks);
    // A kill that lands after the writer printed "done" (while it exits) interrupted nothing.
    const bool interrupted = run.killed && !acks.done;
    if (interrupted) {
      ++kills;
      ++round_kills;
      if (!acks.measurements.empty() || !acks.events.empty()) ++round_kills_acknowledged;
    }
    std::printf("run %d: %s after %d ms, %zu rows acknowledged, %d frames journaled\n", runs,
                interrupted ? "killed" : "finished before the kill", after,
                acks.measurements.size() - before, journaled);
    if (acks.done) {
      check_completed(db(), report(), acks, round_kills, round_kills_acknowledged);
      ++round;
      round_kills = round_kills_acknowledged = 0;
      acks = Acks{};
    }
  }
  EXPECT_EQ(kills, kTrials);
  // The last round's session is resumed to completion.
  const tofnav::test::ChildRun last = tofnav::test::run_child(argv(), std::nullopt);
  ASSERT_EQ(last.exit_code, 0) << last.err;
  parse(last, acks);
  check_completed(db(), report(), acks, round_kills, round_kills_acknowledged);
}

}  // namespace
}  // namespace tofnav::nav
