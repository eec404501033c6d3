#include "nav/journal.hpp"

#include <sqlite3.h>

#include <fstream>
#include <iterator>
#include <random>

#include <gtest/gtest.h>

#include "support/data.hpp"

namespace tofnav::nav {
namespace {

namespace fs = std::filesystem;

MeasurementRow full_row(int frame) {
  MeasurementRow m;
  m.frame = frame;
  m.t_ms = 1000.5 + frame;
  m.validity = "current";
  m.reason = "";
  m.impactor_status = "tracking";
  m.reference_status = "tracking";
  m.impactor_t_ms = 990.25 + frame;
  m.reference_t_ms = 991.125 + frame;
  m.shown_frame = frame;
  m.age_ms = 10.25;
  Pose16 p{};
  for (int i = 0; i < 16; ++i) p[static_cast<std::size_t>(i)] = 0.1 * i + 1.0 / 3.0 + frame;
  m.impactor_to_reference = p;
  m.axis = std::array<double, 3>{0.6, 0.25, -0.76};
  m.centre = std::array<double, 3>{80, -30, -75.5};
  m.angles_deg = std::array<double, 6>{40.1, 15.2, 38.3, 19.4, 42.5, 22.6};
  m.in_safe_zone = true;
  m.truth_ri_deg = 40.0;
  m.truth_ra_deg = 15.0;
  m.extra = R"({"t_drf_ms":3.5})";
  return m;
}

TEST(Journal, RowsRoundTripExactlyWithSequenceNumbersInCommitOrder) {
  const fs::path db = tofnav::test::scratch_dir("journal") / "j.db";
  std::int64_t session = 0;
  {
    Result<Journal> j = Journal::open(db, Journal::Mode::write);
    ASSERT_TRUE(j.ok()) << j.error();
    Result<std::int64_t> id = j->create_session("unit test", R"({"side":"left"})");
    ASSERT_TRUE(id.ok()) << id.error();
    session = *id;
    EventRow e;
    e.kind = "session_created";
    e.phase = "tool_check";
    EXPECT_EQ(*j->append_event(session, e), 1);
    EXPECT_EQ(*j->append_measurement(session, full_row(0)), 2);
    MeasurementRow bare;  // everything optional left empty
    bare.frame = 1;
    bare.validity = "lost";
    bare.reason = "impactor lost; no reading yet";
    bare.impactor_status = "lost";
    bare.reference_status = "tracking";
    EXPECT_EQ(*j->append_measurement(session, bare), 3);
    e.kind = "note";
    e.frame = 1;
    e.t_ms = 1001.5;
    e.detail = R"({"message":"x, \"quoted\""})";
    EXPECT_EQ(*j->append_event(session, e), 4);
    // A second session counts from 1 again.
    const auto other = j->create_session("other", "{}");
    EXPECT_EQ(*j->append_event(*other, e), 1);
    EXPECT_EQ(*j->append_event(session, e), 5);
  }
  Result<Journal> r = Journal::open(db, Journal::Mode::read);
  ASSERT_TRUE(r.ok()) << r.error();
  const Result<SessionRecord> rec = r->read_session(session);
  ASSERT_TRUE(rec.ok()) << rec.error();
  EXPECT_EQ(rec->info.source, "unit test");
  EXPECT_EQ(rec->info.setup, R"({"side":"left"})");
  EXPECT_FALSE(rec->info.finished_utc);
  ASSERT_EQ(rec->events.size(), 3u);
  ASSERT_EQ(rec->measurements.size(), 2u);
  EXPECT_EQ(rec->events[1].detail, R"({"message":"x, \"quoted\""})");
  EXPECT_EQ(*rec->events[1].frame, 1);
  EXPECT_FALSE(rec->events[0].frame);
  const MeasurementRow& m = rec->measurements[0];
  const MeasurementRow want = full_row(0);
  EXPECT_EQ(m.seq, 2);
  EXPECT_EQ(m.t_ms, want.t_ms);
  EXPECT_EQ(m.impactor_t_ms, want.impactor_t_ms);
  EXPECT_EQ(*m.impactor_to_reference, *want.impactor_to_reference);  // bit-exact (%.17g)
  EXPECT_FALSE(m.reference_to_camera);
  EXPECT_EQ(*m.axis, *want.axis);
  EXPECT_EQ(*m.angles_deg, *want.angles_deg);
  EXPECT_EQ(*m.in_safe_zone, true);
  EXPECT_EQ(m.extra, want.extra);
  const MeasurementRow& b = rec->measurements[1];
  EXPECT_FALSE(b.angles_deg || b.axis || b.age_ms || b.shown_frame || b.impactor_to_reference ||
               b.in_safe_zone || b.truth_ri_deg);
  EXPECT_EQ(b.reason, "impactor lost; no reading yet");
  EXPECT_FALSE(r->append_event(session, EventRow{}).ok());
}

TEST(Journal, ASecondWriterIsToldTheJournalIsLocked) {
  const fs::path db = tofnav::test::scratch_dir("journal") / "j.db";
  {
    Result<Journal> first = Journal::open(db, Journal::Mode::write);
    ASSERT_TRUE(first.ok()) << first.error();
    const Result<Journal> second = Journal::open(db, Journal::Mode::write);
    ASSERT_FALSE(second.ok());
    EXPECT_NE(second.error().find("locked by another process"), std::string::npos)
        << second.error();
    EXPECT_NE(second.error().find(db.string()), std::string::npos);
    const Result<Journal> reader = Journal::open(db, Journal::Mode::read);
    ASSERT_FALSE(reader.ok());
    EXPECT_NE(reader.error().find("locked"), std::string::npos) << reader.error();
  }
  EXPECT_TRUE(Journal::open(db, Journal::Mode::write).ok());
}

TEST(Journal, WrongFilesGiveClearErrors) {
  const fs::path dir = tofnav::test::scratch_dir("journal");
  EXPECT_NE(
      Journal::open(dir / "missing.db", Journal::Mode::read).error().find("no such journal file"),
      std::string::npos);
  EXPECT_NE(Journal::open(dir, Journal::Mode::write).error().find("is a directory"),
            std::string::npos);
  {
    std::ofstream(dir / "text.db") << "this is not a database, just some text that is long enough "
                                      "to fill a header of a hundred bytes or so................\n";
  }
  for (auto mode : {Journal::Mode::read, Journal::Mode::write}) {
    const auto r = Journal::open(dir / "text.db", mode);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().find("not a tofnav journal"), std::string::npos) << r.error();
  }
  // Another application's SQLite database.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "other.db").c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE t(x); PRAGMA application_id=42;", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  auto r = Journal::open(dir / "other.db", Journal::Mode::write);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("application_id 0x0000002a"), std::string::npos) << r.error();
  // A journal of a newer schema.
  ASSERT_TRUE(Journal::open(dir / "new.db", Journal::Mode::write).ok());
  ASSERT_EQ(sqlite3_open((dir / "new.db").c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "PRAGMA user_version=2;", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  r = Journal::open(dir / "new.db", Journal::Mode::read);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("schema version 2, this tofnav reads version 1"), std::string::npos)
      << r.error();
  // An empty file is not a journal to read (but becomes one when written).
  std::ofstream(dir / "empty.db").close();
  EXPECT_NE(Journal::open(dir / "empty.db", Journal::Mode::read).error().find("empty file"),
            std::string::npos);
  EXPECT_TRUE(Journal::open(dir / "empty.db", Journal::Mode::write).ok());
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Issue 21: opening another application's SQLite file switched it to WAL (and so rewrote its
// header) before refusing it. Nothing is written to a file that is not ours.
TEST(Journal, AForeignDatabaseIsRefusedAndLeftByteForByteUnchanged) {
  const fs::path dir = tofnav::test::scratch_dir("journal");
  const struct {
    const char* name;
    const char* sql;
    const char* expected;
  } foreign[] = {
      {"other.db", "CREATE TABLE t(x); INSERT INTO t VALUES(1); PRAGMA application_id=42;",
       "application_id 0x0000002a"},
      {"plain.db", "CREATE TABLE notes(id INTEGER PRIMARY KEY, text TEXT);",
       "application_id 0x00000000"},
      // Our id and version, another application's tables.
      {"lookalike.db",
       "CREATE TABLE sessions(x); PRAGMA application_id=1952869994; PRAGMA user_version=1;",
       "not the tofnav journal schema"},
  };
  for (const auto& f : foreign) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((dir / f.name).c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, f.sql, nullptr, nullptr, nullptr), SQLITE_OK) << f.name;
    sqlite3_close(db);
    const std::string before = bytes_of(dir / f.name);
    for (auto mode : {Journal::Mode::write, Journal::Mode::read}) {
      const auto r = Journal::open(dir / f.name, mode);
      ASSERT_FALSE(r.ok()) << f.name;
      EXPECT_NE(r.error().find(f.expected), std::string::npos) << r.error();
    }
    EXPECT_EQ(bytes_of(dir / f.name), before) << f.name << " was changed";
    EXPECT_FALSE(fs::exists(dir / (std::string(f.name) + "-wal"))) << f.name;
    EXPECT_FALSE(fs::exists(dir / (std::string(f.name) + "-shm"))) << f.name;
  }
}

/// Reads everything; returns the error or "".
std::string read_all(const fs::path& db) {
  Result<Journal> j = Journal::open(db, Journal::Mode::read);
  if (!j) return j.error();
  const auto sessions = j->sessions();
  if (!sessions) return sessions.error();
  for (const SessionInfo& s : *sessions) {
    const auto rec = j->read_session(s.id);
    if (!rec) return rec.error();
  }
  return "";
}

TEST(Journal, TruncatedAndBitFlippedFilesNeverCrash) {
  const fs::path dir = tofnav::test::scratch_dir("journal");
  const fs::path good = dir / "good.db";
  {
    Result<Journal> j = Journal::open(good, Journal::Mode::write);
    ASSERT_TRUE(j.ok());
    const auto id = j->create_session("fuzz", "{}");
    for (int f = 0; f < 300; ++f) ASSERT_TRUE(j->append_measurement(*id, full_row(f)).ok());
  }  // closed: the WAL is checkpointed into the file
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 8192u);
  ASSERT_EQ(read_all(good), "");
  std::mt19937_64 rng(3);
  int errors = 0, cases = 0;
  auto attempt = [&](const std::string& content) {
    const fs::path p = dir / "bad.db";
    fs::remove(p);
    fs::remove(dir / "bad.db-wal");
    fs::remove(dir / "bad.db-shm");
    std::ofstream(p, std::ios::binary) << content;
    const std::string e = read_all(p);
    ++cases;
    if (!e.empty()) {
      ++errors;
      EXPECT_NE(e.find(p.string()), std::string::npos) << "error must name the file: " << e;
    }
  };
  for (std::size_t n : {std::size_t{0}, std::size_t{50}, std::size_t{100}, std::size_t{4096},
                        bytes.size() / 2, bytes.size() - 1}) {
    attempt(bytes.substr(0, n));
  }
  std::uniform_int_distribution<std::size_t> where(0, bytes.size() - 1);
  for (int i = 0; i < 60; ++i) {
    std::string flipped = bytes;
    for (int k = 0; k < 1 + i % 8; ++k) flipped[where(rng)] ^= static_cast<char>(1 << (k % 8));
    attempt(flipped);
  }
  std::printf("%d of %d damaged journals reported an error, none crashed\n", errors, cases);
  EXPECT_GT(errors, 5);
}

}  // namespace
}  // namespace tofnav::nav
