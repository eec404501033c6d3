// The navigation driver on analytic tracker output: a static DRF, a pointer that pivots in a
// divot and then rests on each landmark, an impactor held at a known cup orientation. The
// workflow must go through every phase, never take the divot for a landmark, journal each step
// once (also across a resume), and give the cup angles of the truth.
#include "pipeline/navigation_run.hpp"

#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>

#include "geometry/rigid.hpp"
#include "nav/cup_angles.hpp"
#include "nav/journal.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;
using Eigen::Isometry3d;
using Eigen::Vector3d;

constexpr double kDeg = std::numbers::pi / 180.0;

Isometry3d pose(const Vector3d& axis_angle, const Vector3d& t) {
  Isometry3d p = Isometry3d::Identity();
  if (axis_angle.norm() > 0)
    p.linear() = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

struct Scene {
  Isometry3d drf_to_camera = pose({0.3, -0.2, 0.1}, {20, -30, 800});
  Isometry3d pelvis_to_drf = pose({-0.2, 0.4, 0.25}, {-60, 40, -120});
  Vector3d tip{0, -180, 0};
  // Pelvic frame (R, A, S): the pubic tubercles lie in the APP.
  Vector3d landmarks[4] = {{115, 0, 0}, {-115, 0, 0}, {25, 0, -90}, {-25, 0, -90}};
  Vector3d divot{0, 50, 0};
  Vector3d cup_centre{100, -20, -60};
  double ri = 40 * kDeg, ra = 15 * kDeg;
  std::vector<FrameResult> frames;

  Isometry3d pelvis_to_camera() const { return drf_to_camera * pelvis_to_drf; }
  /// A pointer pose (pelvis frame) with its tip at `at`, shaft tilted by `tilt` about `about`.
  Isometry3d pointer_at(const Vector3d& at, double tilt = 0, double azimuth = 0) const {
    Eigen::Matrix3d r0 = Eigen::AngleAxisd(-0.5, Vector3d::UnitX()).toRotationMatrix();
    const Vector3d shaft = (r0 * tip).normalized();
    const Vector3d about = Eigen::AngleAxisd(azimuth, shaft) * shaft.unitOrthogonal();
    const Eigen::Matrix3d r = Eigen::AngleAxisd(tilt, about).toRotationMatrix() * r0;
    Isometry3d p = Isometry3d::Identity();
    p.linear() = r;
    p.translation() = at - r * tip;
    return p;
  }
  void add(std::optional<Isometry3d> pointer_in_pelvis, std::optional<Isometry3d> cup_in_pelvis) {
    FrameResult r;
    r.index = static_cast<int>(frames.size());
    r.t_ms = r.index * 1000.0 / 30.0;
    r.reference_status = TrackStatus::tracking;
    r.reference_to_camera = drf_to_camera;
    r.tools.push_back({"pelvic-drf", TrackStatus::tracking, drf_to_camera, 4, 0.2});
    ToolPose p{"pointer", TrackStatus::lost, Isometry3d::Identity(), 0, 0};
    if (pointer_in_pelvis) {
      p.status = TrackStatus::tracking;
      p.to_camera = pelvis_to_camera() * *pointer_in_pelvis;
      p.markers_used = 4;
    }
    r.tools.push_back(p);
    r.has_instrument = true;
    sensor::FrameTruth truth;
    truth.objects["pelvis"].to_camera = pelvis_to_camera();
    if (cup_in_pelvis) {
      r.instrument.status = TrackStatus::tracking;
      // As the pipeline: a first acquisition is tracking, confirmed from the next frame on.
      r.instrument_confirmed = !frames.empty() && frames.back().has_instrument &&
                               frames.back().instrument.status == TrackStatus::tracking;
      r.instrument.model_to_camera = pelvis_to_camera() * *cup_in_pelvis;
      truth.objects["impactor"].to_camera = r.instrument.model_to_camera;
      truth.objects["impactor"].visible_fraction = 0.8;
    }
    r.truth = truth;
    frames.push_back(r);
  }
  Isometry3d cup() const {
    const Vector3d a = nav::axis_from_radiographic(ri, ra, nav::HipSide::right);
    Isometry3d c = Isometry3d::Identity();
    c.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), a).toRotationMatrix();
    c.translation() = cup_centre;
    return c;
  }

  Scene() {
    const Isometry3d away = pose({0, 0, 0}, {0, 300, 200});
    for (int i = 0; i < 20; ++i) add(std::nullopt, cup());  // tool check: impactor shown
    for (int i = 0; i < 60; ++i)
      add(pointer_at(divot, 25 * kDeg, i * 2 * std::numbers::pi / 30), std::nullopt);
    Vector3d from = divot;
    for (const Vector3d& lm : landmarks) {
      for (int i = 1; i <= 12; ++i) {
        const Vector3d hover = lm + Vector3d(0, 60, 20);
        const Vector3d at =
            i <= 6 ? from + (hover - from) * (i / 6.0) : hover + (lm - hover) * ((i - 6) / 6.0);
        add(pointer_at(at), std::nullopt);
      }
      for (int i = 0; i < 45; ++i) add(pointer_at(lm), std::nullopt);  // 1.5 s still
      from = lm;
    }
    for (int i = 0; i < 10; ++i) add(pointer_at(from + Vector3d(0, 10.0 * i, 0)), std::nullopt);
    (void)away;
    for (int i = 0; i < 10; ++i) add(std::nullopt, std::nullopt);
    for (int i = 0; i < 60; ++i) add(std::nullopt, cup());
  }
};

struct Journaled {
  int measurements = 0;
  std::map<std::string, int> events;
  bool finished = false;
};

Journaled read_journal(const fs::path& db) {
  Journaled out;
  auto j = nav::Journal::open(db, nav::Journal::Mode::read);
  EXPECT_TRUE(j) << j.error();
  if (!j) return out;
  auto sessions = j->sessions();
  EXPECT_TRUE(sessions && sessions->size() == 1u);
  if (!sessions || sessions->empty()) return out;
  auto rec = j->read_session(sessions->front().id);
  EXPECT_TRUE(rec) << rec.error();
  if (!rec) return out;
  out.measurements = static_cast<int>(rec->measurements.size());
  for (const auto& e : rec->events) out.events[e.kind]++;
  out.finished = sessions->front().finished_utc.has_value();
  return out;
}

NavigationRunOptions options(const fs::path& dir) {
  NavigationRunOptions o;
  o.journal = dir / "session.db";
  o.report_dir = dir / "report";
  o.source = "analytic";
  o.report.gnuplot = "";  // no plots needed here
  return o;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("tofnav_navrun_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(NavigationRun, GoesThroughTheWorkflowAndMeasuresTheTrueAngles) {
  const Scene scene;
  const fs::path dir = fresh_dir("full");
  int navigation_frames = 0;
  fs::path report;
  {
    auto run = NavigationRun::start(options(dir));
    ASSERT_TRUE(run) << run.error();
    std::vector<std::string> events;
    run->on_frame([&](const NavigationFrameReport& f) {
      for (const auto& e : f.events) events.push_back(e);
    });
    for (const FrameResult& f : scene.frames) run->consume(f);
    auto summary = run->finish();
    ASSERT_TRUE(summary) << summary.error();
    ASSERT_TRUE(summary->final);
    const nav::CupAngles& a = summary->final->reading.angles;
    EXPECT_NEAR(a.radiographic_inclination, scene.ri, 1e-9);
    EXPECT_NEAR(a.radiographic_anteversion, scene.ra, 1e-9);
    ASSERT_TRUE(summary->final_truth);
    ASSERT_TRUE(summary->navigation_errors);
    EXPECT_LT(summary->navigation_errors->inclination.max, 1e-6);
    EXPECT_GT(summary->navigation_frames, 80);  // from the last capture to the end
    EXPECT_EQ(summary->current_frames, 59);     // the acquisition's frame is not confirmed
    // The digitised landmarks are the landmarks, not the divot.
    const auto& reg = run->session().workflow().registration();
    ASSERT_TRUE(reg);
    EXPECT_LT((reg->landmarks.asis_right - scene.pelvis_to_drf * scene.landmarks[0]).norm(), 1e-6);
    EXPECT_LT(
        (*reg->landmarks.pubic_tubercle_left - scene.pelvis_to_drf * scene.landmarks[3]).norm(),
        1e-6);
    const auto& check = run->session().workflow().tool_check();
    ASSERT_TRUE(check && check->pivot);
    EXPECT_LT((check->pivot->tip_in_marker - scene.tip).norm(), 1e-6);
    navigation_frames = summary->navigation_frames;
    report = summary->report;
  }  // the run holds the journal exclusively until it is gone
  const Journaled j = read_journal(dir / "session.db");
  EXPECT_TRUE(j.finished);
  EXPECT_EQ(j.measurements, navigation_frames);
  EXPECT_EQ(j.events.at("tools_checked"), 1);
  EXPECT_EQ(j.events.at("landmark_captured"), 4);
  EXPECT_EQ(j.events.at("navigation_started"), 1);
  EXPECT_EQ(j.events.at("final_recorded"), 1);
  EXPECT_TRUE(fs::exists(report));
}

// Lowers the file size limit (as `ulimit -f` does) to 1 byte while it lives: every write that
// extends the journal fails with EFBIG (SIGXFSZ ignored meanwhile).
class FileSizeLimit {
 public:
  FileSizeLimit() {
    getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit tight = saved_;
    tight.rlim_cur = 1;
    setrlimit(RLIMIT_FSIZE, &tight);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = nullptr;
};

// Issue 21: after a journal write error the run emitted nothing more and said so only when the
// stream ended. The frame whose write failed says so, and the stop flag ends the stream.
TEST(NavigationRun, AJournalWriteErrorSurfacesInItsFrameAndStopsTheRun) {
  const Scene scene;
  const fs::path dir = fresh_dir("journal-error");
  auto run = NavigationRun::start(options(dir));
  ASSERT_TRUE(run) << run.error();
  std::vector<NavigationFrameReport> reports;
  run->on_frame([&](const NavigationFrameReport& f) { reports.push_back(f); });
  ASSERT_NE(run->stop_flag(), nullptr);
  std::size_t k = 0;
  for (; k < scene.frames.size() && run->session().phase() != nav::Phase::navigation; ++k)
    run->consume(scene.frames[k]);
  ASSERT_EQ(run->session().phase(), nav::Phase::navigation);
  ASSERT_TRUE(reports.back().journal_error.empty());
  EXPECT_FALSE(run->stop_flag()->load());
  const std::size_t before = reports.size();
  {
    const FileSizeLimit full;
    run->consume(scene.frames[k]);
  }
  ASSERT_EQ(reports.size(), before + 1) << "the failing frame is reported";
  const NavigationFrameReport& failed = reports.back();
  EXPECT_EQ(failed.index, scene.frames[k].index);
  EXPECT_NE(failed.journal_error.find("session.db"), std::string::npos) << failed.journal_error;
  EXPECT_EQ(failed.seq, 0);  // nothing acknowledged
  ASSERT_TRUE(run->error());
  EXPECT_EQ(*run->error(), failed.journal_error);
  EXPECT_TRUE(run->stop_flag()->load());
  run->consume(scene.frames[k + 1]);  // a frame the loop still had: not journaled, not shown
  EXPECT_EQ(reports.size(), before + 1);
  const auto summary = run->finish();
  ASSERT_FALSE(summary);
  EXPECT_NE(summary.error().find("session.db"), std::string::npos) << summary.error();
}

TEST(NavigationRun, ResumeAfterAStopAnywhereJournalsEachStepOnce) {
  const Scene scene;
  const int n = static_cast<int>(scene.frames.size());
  int expected = 0;
  {
    auto run = NavigationRun::start(options(fresh_dir("resume_reference")));
    ASSERT_TRUE(run) << run.error();
    for (const FrameResult& f : scene.frames) run->consume(f);
    auto summary = run->finish();
    ASSERT_TRUE(summary) << summary.error();
    expected = summary->navigation_frames;
  }
  for (int stop_at : {10, 100, 180, 330, n - 30, n}) {
    SCOPED_TRACE("stopped after frame " + std::to_string(stop_at));
    const fs::path dir = fresh_dir("resume_" + std::to_string(stop_at));
    {
      auto run = NavigationRun::start(options(dir));
      ASSERT_TRUE(run) << run.error();
      for (int i = 0; i < stop_at; ++i) run->consume(scene.frames[i]);
      // Dropped without finish(): what a kill leaves behind, the journal as committed.
    }
    {
      NavigationRunOptions o = options(dir);
      o.resume = true;
      auto run = NavigationRun::start(o);
      ASSERT_TRUE(run) << run.error();
      for (const FrameResult& f : scene.frames) run->consume(f);
      auto summary = run->finish();
      ASSERT_TRUE(summary) << summary.error();
      EXPECT_NEAR(summary->final->reading.angles.radiographic_inclination, scene.ri, 1e-9);
    }
    const Journaled j = read_journal(dir / "session.db");
    EXPECT_TRUE(j.finished);
    EXPECT_EQ(j.measurements, expected);
    EXPECT_EQ(j.events.at("tools_checked"), 1);
    EXPECT_EQ(j.events.at("landmark_captured"), 4);
    EXPECT_EQ(j.events.at("navigation_started"), 1);
  }
}

TEST(NavigationRun, LandmarksFromAPlanNeedNoPointer) {
  const Scene scene;
  const fs::path dir = fresh_dir("plan");
  NavigationRunOptions o = options(dir);
  nav::Plan& plan = o.plan.emplace();  // in place: g++ 12 -O2 + ASan warns on the copy
  plan.landmarks.asis_right = scene.pelvis_to_drf * scene.landmarks[0];
  plan.landmarks.asis_left = scene.pelvis_to_drf * scene.landmarks[1];
  plan.landmarks.pubic_tubercle_right = scene.pelvis_to_drf * scene.landmarks[2];
  plan.landmarks.pubic_tubercle_left = scene.pelvis_to_drf * scene.landmarks[3];
  auto run = NavigationRun::start(o);
  ASSERT_TRUE(run) << run.error();
  // Only the impactor frames: no pointer anywhere.
  for (const FrameResult& f : scene.frames) {
    if (f.instrument.status == TrackStatus::tracking) run->consume(f);
  }
  auto summary = run->finish();
  ASSERT_TRUE(summary) << summary.error();
  EXPECT_NEAR(summary->final->reading.angles.radiographic_inclination, scene.ri, 1e-9);
  EXPECT_NEAR(summary->final->reading.angles.radiographic_anteversion, scene.ra, 1e-9);
  EXPECT_EQ(run->session().workflow().registration()->source, nav::LandmarkSource::plan);
}

TEST(NavigationRun, AnImplausiblePlanIsRefusedBeforeTheSessionStarts) {
  const Scene scene;
  const fs::path dir = fresh_dir("badplan");
  NavigationRunOptions o = options(dir);
  nav::Plan& plan = o.plan.emplace();
  plan.landmarks.asis_right = {40, 0, 0};  // 80 mm between the ASIS: no adult pelvis
  plan.landmarks.asis_left = {-40, 0, 0};
  plan.landmarks.symphysis = Eigen::Vector3d(0, 0, -90);
  auto run = NavigationRun::start(o);
  ASSERT_FALSE(run);
  EXPECT_NE(run.error().find("plan"), std::string::npos) << run.error();
  EXPECT_FALSE(fs::exists(dir / "session.db"));
}

TEST(NavigationRun, AStreamWithoutPivotSaysWhatIsMissing) {
  Scene scene;
  const fs::path dir = fresh_dir("nopivot");
  auto run = NavigationRun::start(options(dir));
  ASSERT_TRUE(run) << run.error();
  for (int i = 0; i < 20; ++i) run->consume(scene.frames[i]);  // impactor only
  auto summary = run->finish();
  ASSERT_FALSE(summary);
  EXPECT_NE(summary.error().find("tool check incomplete"), std::string::npos) << summary.error();
  EXPECT_NE(summary.error().find("pointer was never tracked"), std::string::npos);
  EXPECT_NE(summary.error().find("pivot"), std::string::npos);
}

}  // namespace
}  // namespace tofnav::pipeline
