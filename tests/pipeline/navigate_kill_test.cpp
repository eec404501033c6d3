// `tofnav navigate` killed with SIGKILL at random moments: every row it acknowledged (printed
// after its commit returned) is in the journal, and `--resume` completes the session with each
// frame journaled once. Runs on a simulated thr recording made once for the suite.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nav/journal.hpp"
#include "nav/kill_harness.hpp"
#include "support/data.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;

constexpr int kTrials = 10;

const std::string kExe = TOFNAV_EXE;

struct Acks {
  std::map<std::int64_t, int> measurements;  // seq -> frame
  std::map<std::int64_t, std::string> events;
  std::optional<nlohmann::json> final;
};

void parse(const test::ChildRun& run, Acks& acks) {
  for (const std::string& line : run.lines) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "not JSON: " << line;
    if (j.contains("final")) {
      acks.final = j;
      continue;
    }
    for (const auto& a : j.value("acks", nlohmann::json::array())) {
      const auto seq = a["seq"].get<std::int64_t>();
      if (a["kind"] == "measurement") {
        acks.measurements[seq] = j["index"].get<int>();
      } else {
        acks.events[seq] = a["kind"].get<std::string>();
      }
    }
  }
}

/// Every acknowledged row is journaled; frames once each, in order. Returns journaled frames.
int check_journal(const fs::path& db, const Acks& acks, bool* finished = nullptr) {
  auto j = nav::Journal::open(db, nav::Journal::Mode::read);
  if (!j) {
    EXPECT_TRUE(acks.measurements.empty() && acks.events.empty()) << j.error();
    return 0;
  }
  auto sessions = j->sessions();
  EXPECT_TRUE(sessions) << sessions.error();
  if (!sessions || sessions->empty()) {
    EXPECT_TRUE(acks.measurements.empty() && acks.events.empty());
    return 0;
  }
  EXPECT_EQ(sessions->size(), 1u) << "a resumed run must not start a second session";
  auto rec = j->read_session(sessions->front().id);
  EXPECT_TRUE(rec) << rec.error();
  if (!rec) return 0;
  if (finished) *finished = sessions->front().finished_utc.has_value();
  std::map<std::int64_t, int> rows;
  std::set<int> frames;
  int last = -1;
  for (const nav::MeasurementRow& m : rec->measurements) {
    rows[m.seq] = m.frame;
    EXPECT_GT(m.frame, last) << "frames journaled once each, in order";
    last = m.frame;
    frames.insert(m.frame);
  }
  std::map<std::int64_t, std::string> events;
  for (const nav::EventRow& e : rec->events) events[e.seq] = e.kind;
  for (const auto& [seq, frame] : acks.measurements) {
    const auto it = rows.find(seq);
    EXPECT_NE(it, rows.end()) << "acknowledged measurement " << seq << " (frame " << frame
                              << ") missing";
    if (it != rows.end()) {
      EXPECT_EQ(it->second, frame);
    }
  }
  for (const auto& [seq, kind] : acks.events) {
    const auto it = events.find(seq);
    EXPECT_NE(it, events.end()) << "acknowledged event " << seq << " (" << kind << ") missing";
    if (it != events.end()) {
      EXPECT_EQ(it->second, kind);
    }
  }
  return static_cast<int>(frames.size());
}

class NavigateKill : public testing::Test {
 protected:
  static void SetUpTestSuite() {
#ifdef TOFNAV_SANITIZED
    return;  // see the test
#endif
    dir_ = test::scratch_dir("navigate_kill");
    const test::ChildRun sim =
        test::run_child({kExe, "simulate", "--scene", "thr", "--supersampling", "1", "--no-color",
                         "--overwrite", "-o", (dir_ / "thr").string()},
                        std::nullopt, std::chrono::minutes(20));
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
  }
  static fs::path dir_;
};
fs::path NavigateKill::dir_;

TEST_F(NavigateKill, AcknowledgedRowsSurviveAndResumeCompletesTheSession) {
#ifdef TOFNAV_SANITIZED
  GTEST_SKIP() << "21 whole navigation runs: too slow under the sanitizers; the journal's own "
                  "kill test (tests/nav) and the resume test of the driver run there";
#endif
  const fs::path rec = dir_ / "thr";
  // An uninterrupted run: how long it takes and how many frames it journals.
  const fs::path ref_db = dir_ / "reference.db";
  fs::remove(ref_db);
  const auto t0 = std::chrono::steady_clock::now();
  const test::ChildRun full =
      test::run_child({kExe, "navigate", rec.string(), "--session", ref_db.string(), "--json"},
                      std::nullopt, std::chrono::minutes(20));
  const double full_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(full.exit_code, 0) << full.err;
  Acks ref;
  parse(full, ref);
  ASSERT_TRUE(ref.final);
  bool finished = false;
  const int frames = check_journal(ref_db, ref, &finished);
  EXPECT_TRUE(finished);
  ASSERT_GT(frames, 30) << "navigation reached on the simulated thr recording";
  std::printf("uninterrupted: %.1f s, %d navigation frames journaled\n", full_ms / 1000, frames);

  std::mt19937 rng(20261216u);
  std::uniform_real_distribution<double> when(0.02, 0.98);
  for (int trial = 0; trial < kTrials; ++trial) {
    const fs::path db = dir_ / ("trial-" + std::to_string(trial) + ".db");
    for (const char* s : {"", "-wal", "-shm"}) fs::remove(db.string() + s);
    const auto after = std::chrono::milliseconds(static_cast<int>(when(rng) * full_ms));
    const test::ChildRun killed =
        test::run_child({kExe, "navigate", rec.string(), "--session", db.string(), "--json"}, after,
                        std::chrono::minutes(20));
    Acks acks;
    parse(killed, acks);
    const int journaled = check_journal(db, acks);
    std::printf(
        "trial %d: %s after %lld ms, %zu measurements and %zu events acknowledged, %d "
        "frames journaled\n",
        trial, killed.killed ? "killed" : "finished", static_cast<long long>(after.count()),
        acks.measurements.size(), acks.events.size(), journaled);
    EXPECT_TRUE(killed.killed || killed.exit_code == 0) << killed.err;
    if (!killed.killed) continue;
    if (!fs::exists(db)) continue;  // killed before the journal existed: nothing to resume
    const test::ChildRun resumed = test::run_child(
        {kExe, "navigate", rec.string(), "--session", db.string(), "--json", "--resume"},
        std::nullopt, std::chrono::minutes(20));
    if (acks.measurements.empty() && acks.events.empty() && resumed.exit_code != 0) {
      // Killed while the session was being created: a fresh run starts it.
      EXPECT_NE(resumed.err.find("no unfinished session"), std::string::npos) << resumed.err;
      continue;
    }
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    parse(resumed, acks);
    ASSERT_TRUE(acks.final);
    bool done = false;
    EXPECT_EQ(check_journal(db, acks, &done), frames) << "every navigation frame, once";
    EXPECT_TRUE(done) << "--resume completes the session";
    EXPECT_NEAR((*acks.final)["final"]["radiographic_inclination_deg"].get<double>(),
                (*ref.final)["final"]["radiographic_inclination_deg"].get<double>(), 1e-9)
        << "the same final record as the uninterrupted run";
  }
}

}  // namespace
}  // namespace tofnav::pipeline
