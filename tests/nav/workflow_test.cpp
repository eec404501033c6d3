#include "nav/workflow.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "nav/nav_fixtures.hpp"

namespace tofnav::nav {
namespace {

using fixtures::impactor_pose;
using fixtures::tracked_frame;

PivotCalibration good_pivot() {
  PivotCalibration p;
  p.ok = true;
  p.rms = 0.3;
  p.samples = 100;
  return p;
}

ToolCheck all_tracked() {
  ToolCheck t;
  t.reference = TrackStatus::tracking;
  t.impactor = TrackStatus::tracking;
  t.pointer = TrackStatus::tracking;
  t.pivot = good_pivot();
  return t;
}

Registration valid_registration(HipSide side = HipSide::right) {
  return *make_registration(LandmarkSource::digitised, fixtures::typical_landmarks(), {}, {}, side);
}

Workflow at_registration() {
  Workflow w;
  EXPECT_TRUE(w.begin(SessionSetup{}).ok());
  EXPECT_TRUE(w.check_tools(all_tracked()).ok());
  return w;
}

TEST(Workflow, HappyPathThroughEveryPhase) {
  Workflow w;
  EXPECT_EQ(w.phase(), Phase::setup);
  ASSERT_TRUE(w.begin(SessionSetup{}).ok());
  EXPECT_EQ(w.phase(), Phase::tool_check);
  ASSERT_TRUE(w.check_tools(all_tracked()).ok());
  EXPECT_EQ(w.phase(), Phase::pelvic_registration);
  ASSERT_TRUE(w.register_pelvis(valid_registration()).ok());
  ASSERT_TRUE(w.start_navigation().ok());
  EXPECT_EQ(w.phase(), Phase::navigation);
  const NavigationDisplay d =
      w.navigate(tracked_frame(0, 500, impactor_pose(radians(41), radians(16), HipSide::right)));
  ASSERT_TRUE(d.is_current()) << d.reason;
  const Result<FinalRecord> f = w.record_final();
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_NEAR(degrees(f->reading.angles.radiographic_inclination), 41, 1e-9);
  EXPECT_EQ(w.phase(), Phase::final_record);
  ASSERT_TRUE(w.report_written().ok());
  EXPECT_EQ(w.phase(), Phase::report);
}

// The final record fits the held cup: readings alternating 40 +- 0.3 deg of inclination give
// 40 (symmetric tilts, no trend); a swing from 30 deg before the hold and readings older than
// the window are left out; a cup drifting at a constant rate is read where it is now.
TEST(Workflow, FinalRecordIsTheHeldCupFittedThroughTime) {
  Workflow w = at_registration();
  ASSERT_TRUE(w.register_pelvis(valid_registration()).ok());
  ASSERT_TRUE(w.start_navigation().ok());
  int frame = 0;
  double t = 0;
  const auto show = [&](double inclination_deg) {
    const NavigationDisplay d = w.navigate(tracked_frame(
        frame++, t, impactor_pose(radians(inclination_deg), radians(15), HipSide::right)));
    t += 33.3;
    return d;
  };
  for (int k = 0; k < 40; ++k) show(25);  // long before: outside the 1 s window
  for (int k = 0; k < 5; ++k) show(30);   // the swing: more than 1 deg from the hold
  for (int k = 0; k < 20; ++k) show(k % 2 ? 40.3 : 39.7);
  const NavigationDisplay last = show(40.3);
  ASSERT_TRUE(last.is_current()) << last.reason;
  const Result<FinalRecord> f = w.record_final();
  ASSERT_TRUE(f.ok()) << f.error();
  // 21 readings, alternating 39.7 / 40.3 and the last two high: the least-squares line through
  // the angles themselves, at the last time (the axis fit agrees to second order).
  std::vector<double> ts, ys;
  for (int k = 0; k < 21; ++k) {
    ts.push_back(33.3 * k);
    ys.push_back(k == 20 || k % 2 ? 40.3 : 39.7);
  }
  double mt = 0, my = 0;
  for (int k = 0; k < 21; ++k) mt += ts[k] / 21, my += ys[k] / 21;
  double sty = 0, stt = 0;
  for (int k = 0; k < 21; ++k)
    sty += (ts[k] - mt) * (ys[k] - my), stt += (ts[k] - mt) * (ts[k] - mt);
  const double line_at_last = my + sty / stt * (ts[20] - mt);
  EXPECT_NEAR(degrees(f->reading.angles.radiographic_inclination), line_at_last, 2e-3);
  EXPECT_LT(std::abs(line_at_last - 40.0), 0.1) << "the held cup, not the last frame's 40.3";
  EXPECT_NEAR(degrees(f->reading.angles.radiographic_anteversion), 15.0, 2e-3);
  EXPECT_EQ(f->reading.frame_index, last.reading->frame_index);

  // A drift of 0.02 deg per frame over the last second: read at the last frame, not 0.3 deg
  // behind it as a mean would be.
  Workflow drift = at_registration();
  ASSERT_TRUE(drift.register_pelvis(valid_registration()).ok());
  ASSERT_TRUE(drift.start_navigation().ok());
  for (int k = 0; k <= 30; ++k) {
    drift.navigate(tracked_frame(
        k, 33.3 * k, impactor_pose(radians(40 + 0.02 * k), radians(15), HipSide::right)));
  }
  EXPECT_NEAR(degrees(drift.record_final()->reading.angles.radiographic_inclination), 40.6, 2e-3);
  // A single current reading is recorded as it is.
  Workflow one = at_registration();
  ASSERT_TRUE(one.register_pelvis(valid_registration()).ok());
  ASSERT_TRUE(one.start_navigation().ok());
  one.navigate(tracked_frame(0, 500, impactor_pose(radians(41), radians(16), HipSide::right)));
  ASSERT_NEAR(degrees(one.record_final()->reading.angles.radiographic_inclination), 41, 1e-9);
}

TEST(Workflow, NavigationRefusesToStartWithoutAValidRegistration) {
  Workflow w;
  Status s = w.start_navigation();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error().find("phase setup"), std::string::npos) << s.error();

  w = at_registration();
  s = w.start_navigation();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error().find("valid pelvic registration"), std::string::npos) << s.error();

  PelvicLandmarks bad = fixtures::typical_landmarks();
  bad.asis_left = bad.asis_right + (bad.asis_left - bad.asis_right) * 0.5;  // 113 mm apart
  const Result<Registration> r =
      make_registration(LandmarkSource::digitised, bad, {}, {}, HipSide::right);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->valid());
  s = w.register_pelvis(*r);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error().find("inter-ASIS distance"), std::string::npos) << s.error();
  EXPECT_FALSE(w.start_navigation().ok());
  EXPECT_EQ(w.phase(), Phase::pelvic_registration);
}

TEST(Workflow, ToolCheckNamesEveryMissingTool) {
  Workflow w;
  ASSERT_TRUE(w.begin(SessionSetup{}).ok());
  ToolCheck t = all_tracked();
  t.impactor = TrackStatus::lost;
  t.pivot->rms = 2.5;
  const Status s = w.check_tools(t);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("impactor is lost"), std::string::npos) << s.error();
  EXPECT_NE(s.error().find("2.50 mm exceeds 1.00 mm"), std::string::npos) << s.error();
  t = all_tracked();
  t.pivot.reset();
  EXPECT_NE(w.check_tools(t).error().find("not calibrated"), std::string::npos);
  EXPECT_EQ(w.phase(), Phase::tool_check);

  // Landmarks from a plan: no pointer needed.
  Workflow plan;
  SessionSetup setup;
  setup.use_pointer = false;
  ASSERT_TRUE(plan.begin(setup).ok());
  ToolCheck no_pointer;
  no_pointer.reference = TrackStatus::tracking;
  no_pointer.impactor = TrackStatus::tracking;
  EXPECT_TRUE(plan.check_tools(no_pointer).ok());
}

TEST(Workflow, FinalRecordNeedsACurrentReading) {
  Workflow w = at_registration();
  ASSERT_TRUE(w.register_pelvis(valid_registration()).ok());
  ASSERT_TRUE(w.start_navigation().ok());
  EXPECT_NE(w.record_final().error().find("no cup reading"), std::string::npos);
  w.navigate(tracked_frame(0, 500, impactor_pose(radians(41), radians(16), HipSide::right)));
  NavigationFrame lost =
      tracked_frame(1, 533, impactor_pose(radians(41), radians(16), HipSide::right));
  lost.impactor_status = TrackStatus::lost;
  w.navigate(lost);
  const Result<FinalRecord> f = w.record_final();
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("not current"), std::string::npos) << f.error();
  EXPECT_EQ(w.phase(), Phase::navigation);
}

TEST(Workflow, WaysBackAndNavigateOutsideNavigation) {
  Workflow w = at_registration();
  const NavigationDisplay idle =
      w.navigate(tracked_frame(0, 500, impactor_pose(radians(41), radians(16), HipSide::right)));
  EXPECT_EQ(idle.validity, Validity::none);
  EXPECT_FALSE(idle.reading);
  EXPECT_NE(idle.reason.find("not navigating"), std::string::npos);

  ASSERT_TRUE(w.register_pelvis(valid_registration()).ok());
  ASSERT_TRUE(w.start_navigation().ok());
  w.navigate(tracked_frame(1, 600, impactor_pose(radians(41), radians(16), HipSide::right)));
  ASSERT_TRUE(w.record_final().ok());
  ASSERT_TRUE(w.reopen_navigation().ok());
  EXPECT_EQ(w.phase(), Phase::navigation);
  EXPECT_FALSE(w.final_record());
  ASSERT_TRUE(w.reregister().ok());
  EXPECT_EQ(w.phase(), Phase::pelvic_registration);
  EXPECT_FALSE(w.registration());
  EXPECT_FALSE(w.start_navigation().ok());
  EXPECT_FALSE(w.report_written().ok());
  for (Phase p : {Phase::setup, Phase::tool_check, Phase::pelvic_registration, Phase::navigation,
                  Phase::final_record, Phase::report}) {
    EXPECT_EQ(phase_from(to_string(p)), p);
  }
}

}  // namespace
}  // namespace tofnav::nav
