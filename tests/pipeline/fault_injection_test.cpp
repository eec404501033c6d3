// Faults injected where the pipeline meets the world (issue 21): a frame source that blocks,
// freezes (repeats its time stamp), goes back in time or gives a time that is no number; poses
// that turn to NaN for a burst of frames; a journal that cannot be written. Each must show in
// the frame it happens in, never show an old scene as current, and end nothing but the run.
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "nav/journal.hpp"
#include "pipeline/file_size_limit.hpp"
#include "pipeline/frame_loop.hpp"
#include "pipeline/frame_times.hpp"
#include "pipeline/navigation_scene.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;
using test::FileSizeLimit;
using test::fresh_dir;
using test::options;
using test::Scene;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Frames with the given time stamps, indices 0, 1, ...
class ScriptedSource : public sensor::FrameSource {
 public:
  explicit ScriptedSource(std::vector<double> t_ms) : t_ms_(std::move(t_ms)) {}
  const sensor::SourceInfo& info() const override { return info_; }
  std::optional<Result<sensor::Frame>> next() override {
    if (i_ >= t_ms_.size()) return std::nullopt;
    sensor::Frame f;
    f.index = static_cast<int>(i_);
    f.t_ms = t_ms_[i_++];
    return Result<sensor::Frame>(std::move(f));
  }

 private:
  sensor::SourceInfo info_;
  std::vector<double> t_ms_;
  std::size_t i_ = 0;
};

struct LoopRun {
  std::vector<int> handled;
  std::vector<std::pair<int, std::string>> errors;
  LoopStats stats;
};

LoopRun run(sensor::FrameSource& source, const std::atomic<bool>* stop = nullptr) {
  LoopRun out;
  out.stats = run_frame_loop(
      source, [&](sensor::Frame&& f, int) { out.handled.push_back(f.index); },
      [&](int index, const std::string& e) { out.errors.emplace_back(index, e); }, LoopOptions{},
      stop);
  return out;
}

TEST(FaultInjection, AFrozenSourcesRepeatedTimeStampsAreDamagedFramesNotProcessed) {
  // Frames 3..6 repeat frame 2's time (a driver handing out its last buffer again).
  ScriptedSource source({0, 33, 66, 66, 66, 66, 66, 99, 132});
  const LoopRun r = run(source);
  EXPECT_EQ(r.handled, (std::vector<int>{0, 1, 2, 7, 8}));
  ASSERT_EQ(r.errors.size(), 4u);
  for (std::size_t k = 0; k < r.errors.size(); ++k) {
    EXPECT_EQ(r.errors[k].first, static_cast<int>(3 + k));  // each in its own frame
    EXPECT_NE(r.errors[k].second.find("frame " + std::to_string(3 + k) + ": time stamp 66.000"),
              std::string::npos)
        << r.errors[k].second;
    EXPECT_NE(r.errors[k].second.find("frozen"), std::string::npos) << r.errors[k].second;
  }
  EXPECT_EQ(r.stats.frames_damaged, 4);
  EXPECT_EQ(r.stats.frames_processed, 5);
}

TEST(FaultInjection, AFrameBackInTimeIsDamagedAndTheStreamGoesOn) {
  // Frame 3 comes late (captured between frames 0 and 1), frame 6 has no time.
  ScriptedSource source({0, 33, 66, 20, 99, 132, kNaN, 165});
  const LoopRun r = run(source);
  EXPECT_EQ(r.handled, (std::vector<int>{0, 1, 2, 4, 5, 7}));
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0].first, 3);
  EXPECT_NE(r.errors[0].second.find("46.000 ms before the last frame taken"), std::string::npos)
      << r.errors[0].second;
  EXPECT_EQ(r.errors[1].first, 6);
  EXPECT_NE(r.errors[1].second.find("not a finite number"), std::string::npos)
      << r.errors[1].second;
}

TEST(FaultInjection, AClockThatRestartedIsTakenAgainAfterThreeFramesInARow) {
  // The device restarted its clock at frame 4: three frames behind, each advancing.
  ScriptedSource source({1000, 1033, 1066, 1099, 0, 33, 66, 99, 132});
  const LoopRun r = run(source);
  EXPECT_EQ(r.handled, (std::vector<int>{0, 1, 2, 3, 6, 7, 8}));
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0].first, 4);
  EXPECT_EQ(r.errors[1].first, 5);
}

TEST(FaultInjection, FrameTimesAloneNeverTakeATimeTwice) {
  FrameTimes times;
  EXPECT_EQ(times.refusal(0, 10), "");
  EXPECT_NE(times.refusal(1, 10), "");
  EXPECT_NE(times.refusal(2, 5), "");
  EXPECT_NE(times.refusal(3, 5), "");  // frozen behind: no restart either
  EXPECT_NE(times.refusal(4, 5), "");
  EXPECT_NE(times.refusal(5, std::numeric_limits<double>::infinity()), "");
  EXPECT_EQ(times.refusal(6, 11), "");
}

// next() blocks on its fourth call until released: a device that stops delivering.
class BlockingSource : public ScriptedSource {
 public:
  BlockingSource() : ScriptedSource({0, 33, 66, 99, 132}) {}
  std::optional<Result<sensor::Frame>> next() override {
    if (calls_++ == 3) {
      std::unique_lock lock(mutex_);
      blocked_ = true;
      changed_.notify_all();
      changed_.wait(lock, [&] { return released_; });
    }
    return ScriptedSource::next();
  }
  void wait_until_blocked() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return blocked_; });
  }
  void release() {
    std::lock_guard lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }

 private:
  int calls_ = 0;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool blocked_ = false, released_ = false;
};

TEST(FaultInjection, AStopWhileTheSourceBlocksEndsTheLoopWithoutTheFrameThatCameAfter) {
  BlockingSource source;
  std::atomic<bool> stop{false};
  std::atomic<int> handled{0};
  std::thread operator_([&] {
    source.wait_until_blocked();
    while (handled.load() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop = true;       // the user stops while no frame comes ...
    source.release();  // ... and then the device hands over one more
  });
  std::vector<int> seen;
  const LoopStats stats = run_frame_loop(
      source,
      [&](sensor::Frame&& f, int) {
        seen.push_back(f.index);
        ++handled;
      },
      nullptr, LoopOptions{}, &stop);
  operator_.join();
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(stats.frames_processed, 3);
}

// A burst of frames whose impactor pose is NaN while the tracker still says `tracking` and the
// pipeline `confirmed` (a numerical fault upstream).
void poison_instrument(FrameResult& r) {
  r.instrument.model_to_camera.matrix().setConstant(kNaN);
}

TEST(FaultInjection, ANaNPoseBurstInNavigationIsNeverCurrentAndTheReadingAfterItIs) {
  Scene scene;
  const int n = static_cast<int>(scene.frames.size());
  const int burst = n - 30;  // in navigation, the impactor in view
  for (int k = burst; k < burst + 5; ++k) poison_instrument(scene.frames[k]);
  auto run_ = NavigationRun::start(options(fresh_dir("nan_impactor")));
  ASSERT_TRUE(run_) << run_.error();
  std::map<int, nav::NavigationDisplay> shown;
  run_->on_frame([&](const NavigationFrameReport& f) {
    if (f.display) shown[f.index] = *f.display;
  });
  for (const FrameResult& f : scene.frames) run_->consume(f);
  ASSERT_TRUE(shown.count(burst - 1) && shown.at(burst - 1).is_current());
  for (int k = burst; k < burst + 5; ++k) {
    const nav::NavigationDisplay& d = shown.at(k);
    EXPECT_FALSE(d.is_current()) << "frame " << k;
    EXPECT_NE(d.reason, "") << "frame " << k;
    ASSERT_TRUE(d.reading) << "frame " << k;  // the last good reading, shown as not current
    EXPECT_TRUE(std::isfinite(d.reading->angles.radiographic_inclination)) << "frame " << k;
    EXPECT_LT(d.reading->frame_index, burst) << "frame " << k;
  }
  EXPECT_TRUE(shown.at(burst + 5).is_current());
  auto summary = run_->finish();
  ASSERT_TRUE(summary) << summary.error();
  EXPECT_NEAR(summary->final->reading.angles.radiographic_inclination, scene.ri, 1e-9);
}

// The check of the DRF on the bone in doubt (a knock not yet confirmed): no reading from those
// frames, the reason says why, the registration still holds, and readings resume after.
TEST(FaultInjection, ADrfInDoubtIsNeverCurrentFromItsFirstFrame) {
  Scene scene;
  const int n = static_cast<int>(scene.frames.size());
  const int doubt = n - 30;  // in navigation, the impactor in view
  for (int k = doubt; k < doubt + 3; ++k) {
    drf::AnchorResult a;
    a.state = drf::AnchorState::suspect;
    a.checked = true;
    a.frame_shift_mm = 3.1;
    scene.frames[k].drf_anchor = a;
  }
  auto run_ = NavigationRun::start(options(fresh_dir("drf_doubt")));
  ASSERT_TRUE(run_) << run_.error();
  std::map<int, nav::NavigationDisplay> shown;
  std::map<int, std::string> registration;
  run_->on_frame([&](const NavigationFrameReport& f) {
    if (f.display) shown[f.index] = *f.display;
    registration[f.index] = f.registration;
  });
  for (const FrameResult& f : scene.frames) run_->consume(f);
  ASSERT_TRUE(shown.count(doubt - 1) && shown.at(doubt - 1).is_current());
  for (int k = doubt; k < doubt + 3; ++k) {
    const nav::NavigationDisplay& d = shown.at(k);
    EXPECT_EQ(d.validity, nav::Validity::unverified) << "frame " << k;
    EXPECT_NE(d.reason.find("the DRF may have moved on the bone (3.1 mm"), std::string::npos)
        << "frame " << k << ": " << d.reason;
    EXPECT_FALSE(d.measured) << "frame " << k;
    ASSERT_TRUE(d.reading) << "frame " << k;
    EXPECT_LT(d.reading->frame_index, doubt) << "frame " << k;
    EXPECT_EQ(registration.at(k), "valid") << "frame " << k;
  }
  EXPECT_TRUE(shown.at(doubt + 3).is_current());
}

TEST(FaultInjection, ANaNDrfBurstWhilePivotingDoesNotHoldBackTheToolCheck) {
  Scene scene;
  // The reference pose is NaN in three frames at the start of the pivoting motion (20..79).
  for (int k = 22; k < 25; ++k) scene.frames[k].reference_to_camera.matrix().setConstant(kNaN);
  Scene clean;
  const auto checked_at = [](const Scene& s) {
    auto run_ = NavigationRun::start(options(fresh_dir("nan_pivot")));
    EXPECT_TRUE(run_) << run_.error();
    int at = -1;
    run_->on_frame([&](const NavigationFrameReport& f) {
      for (const auto& e : f.events)
        if (e == "tools_checked" && at < 0) at = f.index;
    });
    for (const FrameResult& f : s.frames) run_->consume(f);
    const auto& check = run_->session().workflow().tool_check();
    EXPECT_TRUE(check && check->pivot);
    if (check && check->pivot) {
      EXPECT_LT((check->pivot->tip_in_marker - s.tip).norm(), 1e-6);
    }
    return at;
  };
  const int clean_at = checked_at(clean);
  ASSERT_GE(clean_at, 0);
  // Three lost samples cost at most three frames, not the whole pivot window.
  EXPECT_LE(checked_at(scene), clean_at + 3);
}

TEST(FaultInjection, AJournalOnAPathThatCannotBeWrittenIsRefusedAtTheStartNamingIt) {
  const fs::path dir = fresh_dir("unwritable");
  std::ofstream(dir / "not-a-folder") << "a file where the journal's folder should be";
  NavigationRunOptions o = options(dir);
  o.journal = dir / "not-a-folder" / "session.db";
  auto run_ = NavigationRun::start(o);
  ASSERT_FALSE(run_);
  EXPECT_NE(run_.error().find("not-a-folder/session.db"), std::string::npos) << run_.error();
}

TEST(FaultInjection, AJournalThatFillsWhileADamagedFrameIsNotedStopsTheRunAtOnce) {
  const Scene scene;
  auto run_ = NavigationRun::start(options(fresh_dir("full_on_frame_error")));
  ASSERT_TRUE(run_) << run_.error();
  int reported = 0;
  run_->on_frame([&](const NavigationFrameReport&) { ++reported; });
  for (int k = 0; k < 10; ++k) run_->consume(scene.frames[k]);
  {
    const FileSizeLimit full;
    run_->frame_error(10, "frame 10: damaged");
  }
  ASSERT_TRUE(run_->error());
  EXPECT_NE(run_->error()->find("session.db"), std::string::npos) << *run_->error();
  EXPECT_TRUE(run_->stop_flag()->load());
  run_->consume(scene.frames[11]);  // the loop's last frame: neither journaled nor shown
  EXPECT_EQ(reported, 10);
  EXPECT_FALSE(run_->finish());
}

TEST(FaultInjection, AJournalThatFillsAtTheFinalRecordSaysTheJournalFailed) {
  const Scene scene;
  const fs::path dir = fresh_dir("full_on_final");
  auto run_ = NavigationRun::start(options(dir));
  ASSERT_TRUE(run_) << run_.error();
  for (const FrameResult& f : scene.frames) run_->consume(f);
  ASSERT_EQ(run_->session().phase(), nav::Phase::navigation);
  Result<NavigationSummary> summary = fail("not run");
  {
    const FileSizeLimit full;
    summary = run_->finish();
  }
  ASSERT_FALSE(summary);
  EXPECT_NE(summary.error().find("session.db"), std::string::npos) << summary.error();
  // The last display was current: the reading was there, the journal was not.
  EXPECT_EQ(summary.error().find("without a current reading"), std::string::npos)
      << summary.error();
  EXPECT_FALSE(fs::exists(dir / "report"));
}

TEST(FaultInjection, ADamagedFrameWhosePathIsNotUtf8IsJournaledAndTheRunGoesOn) {
  // A Linux path is any bytes: a recording folder named "bad\x81" made the journal's JSON writer
  // throw at the first damaged frame, and navigate ended with "internal error".
  const Scene scene;
  const fs::path dir = fresh_dir("not_utf8");
  {
    auto run_ = NavigationRun::start(options(dir));
    ASSERT_TRUE(run_) << run_.error();
    int reported = 0;
    run_->on_frame([&](const NavigationFrameReport&) { ++reported; });
    for (int k = 0; k < 5; ++k) run_->consume(scene.frames[k]);
    run_->frame_error(5,
                      "/data/bad\x81"
                      "dir/depth/000005.png: truncated file");
    for (int k = 6; k < 10; ++k) run_->consume(scene.frames[k]);
    EXPECT_FALSE(run_->error()) << *run_->error();
    EXPECT_EQ(reported, 9);
  }  // the run closes its journal
  auto journal = nav::Journal::open(dir / "session.db", nav::Journal::Mode::read);
  ASSERT_TRUE(journal) << journal.error();
  auto sessions = journal->sessions();
  ASSERT_TRUE(sessions && sessions->size() == 1u);
  auto record = journal->read_session(sessions->front().id);
  ASSERT_TRUE(record) << record.error();
  int noted = 0;
  for (const nav::EventRow& e : record->events) {
    if (e.kind != "frame_error") continue;
    ++noted;
    EXPECT_EQ(e.frame, 5);
    // The byte that is not UTF-8 becomes U+FFFD; the rest of the message is kept.
    EXPECT_NE(e.detail.find("/data/bad\xef\xbf\xbd"
                            "dir/depth/000005.png"),
              std::string::npos)
        << e.detail;
  }
  EXPECT_EQ(noted, 1);
}

}  // namespace
}  // namespace tofnav::pipeline
