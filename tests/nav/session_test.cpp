#include "nav/session.hpp"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <random>

#include "geometry/rotation.hpp"
#include "nav/journal_writer_poses.hpp"
#include "nav/session_export.hpp"
#include "support/data.hpp"

namespace tofnav::nav {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// create -> tools -> registration -> navigation with `frames` frames.
Session navigating(const fs::path& db, int frames) {
  Result<Session> s = Session::create(db, writer::setup(), "session test");
  EXPECT_TRUE(s.ok()) << s.error();
  EXPECT_TRUE(s->check_tools(writer::tools()).ok());
  EXPECT_TRUE(s->register_pelvis(writer::registration()).ok());
  EXPECT_TRUE(s->start_navigation().ok());
  for (int f = 0; f < frames; ++f) {
    const auto step = s->navigate(writer::frame(f, 1000), writer::extras(f));
    EXPECT_TRUE(step.ok()) << step.error();
    EXPECT_GT(step->seq, 0);
  }
  return std::move(*s);
}

TEST(Session, AWholeSessionIsJournaledAndReported) {
  const fs::path dir = tofnav::test::scratch_dir("session");
  Session s = navigating(dir / "s.db", 80);
  const auto fin = s.record_final();
  ASSERT_TRUE(fin.ok()) << fin.error();
  EXPECT_NEAR(degrees(fin->record.reading.angles.radiographic_inclination),
              degrees(writer::inclination(79)), 1e-9);
  const auto out = s.finish(dir / "report");
  ASSERT_TRUE(out.ok()) << out.error();
  EXPECT_EQ(s.phase(), Phase::report);
  EXPECT_TRUE(fs::exists(out->html));

  const auto rec = s.record();
  ASSERT_TRUE(rec.ok());
  // While this process holds the session, nobody else can write it.
  EXPECT_NE(Session::resume(dir / "s.db").error().find("locked"), std::string::npos);
  s = Session::create(dir / "other.db", writer::setup(), "closes s.db").value();
  EXPECT_TRUE(rec->info.finished_utc);
  std::vector<std::string> kinds;
  for (const EventRow& e : rec->events) kinds.push_back(e.kind);
  const std::vector<std::string> want = {"session_created",    "tools_checked",  "registration",
                                         "navigation_started", "final_recorded", "report_written"};
  EXPECT_EQ(kinds, want);
  EXPECT_EQ(rec->events.back().phase, "report");
  EXPECT_EQ(rec->measurements.size(), 80u);
  // Sequence numbers interleave events and measurements in commit order.
  EXPECT_EQ(rec->measurements.front().seq, 5);
  EXPECT_EQ(rec->events[4].seq, 85);
  // Frame 36 is a lost frame: journaled as lost, showing frame 35's reading.
  const MeasurementRow& lost = rec->measurements[36];
  EXPECT_EQ(lost.validity, "lost");
  EXPECT_EQ(*lost.shown_frame, 35);
  EXPECT_NEAR(*lost.age_ms, 33.0 + 20.0, 1e-9);
  EXPECT_FALSE(lost.angles_deg);

  EXPECT_FALSE(Session::resume(dir / "s.db").ok());
  EXPECT_NE(Session::resume(dir / "s.db").error().find("no unfinished session"), std::string::npos);
}

TEST(Session, ResumeReplaysThePhaseAndShowsTheLastReadingAsStale) {
  const fs::path dir = tofnav::test::scratch_dir("session");
  { Session s = navigating(dir / "s.db", 50); }
  Result<Session> r = Session::resume(dir / "s.db");
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->phase(), Phase::navigation);
  EXPECT_TRUE(r->resume_point().resumed);
  EXPECT_EQ(*r->resume_point().last_frame, 49);
  EXPECT_EQ(r->resume_point().measurements, 50);
  ASSERT_TRUE(r->workflow().registration());
  EXPECT_NEAR(r->workflow().registration()->check.inter_asis, 226.0, 1e-9);
  // The first frame after the restart is lost: the last reading (frame 49) is shown, not current.
  NavigationFrame f = writer::frame(50, 1000);
  f.impactor_status = TrackStatus::lost;
  const auto step = r->navigate(f);
  ASSERT_TRUE(step.ok());
  EXPECT_EQ(step->display.validity, Validity::lost);
  ASSERT_TRUE(step->display.reading);
  EXPECT_EQ(step->display.reading->frame_index, 49);
  EXPECT_NEAR(degrees(step->display.reading->angles.radiographic_inclination),
              degrees(writer::inclination(49)), 1e-9);
  ASSERT_TRUE(r->navigate(writer::frame(51, 1000)).ok());
  ASSERT_TRUE(r->record_final().ok());
  // Killed between the final record and the report: resume lands in final_record.
  const std::int64_t id = r->id();
  r = fail("closed");
  r = Session::resume(dir / "s.db");
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->id(), id);
  EXPECT_EQ(r->phase(), Phase::final_record);
  ASSERT_TRUE(r->workflow().final_record());
  EXPECT_EQ(r->workflow().final_record()->reading.frame_index, 51);
  ReportOptions no_plots;
  no_plots.gnuplot = "";
  ASSERT_TRUE(r->finish(dir / "report", no_plots).ok());
}

// Issue 21: --resume continued a session over frames of another recording. The recording is
// identified by its content (sensor::SourceInfo::content_id), not its path.
TEST(Session, ResumeRefusesASessionRecordedFromAnotherSource) {
  const fs::path dir = tofnav::test::scratch_dir("session");
  {
    Result<Session> s = Session::create(dir / "s.db", writer::setup(),
                                        source_with_content("recording /a", "00000000000000aa"));
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_EQ(s->source(), "recording /a [content 00000000000000aa]");
  }
  const Result<Session> other = Session::resume(dir / "s.db", std::nullopt, "00000000000000bb");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().find("recorded from another source (content 00000000000000aa, this one "
                               "00000000000000bb)"),
            std::string::npos)
      << other.error();
  const Result<Session> same = Session::resume(dir / "s.db", std::nullopt, "00000000000000aa");
  EXPECT_TRUE(same.ok()) << same.error();
}

TEST(Session, ResumeWithAContentIdRefusesASessionJournaledWithoutOne) {
  const fs::path dir = tofnav::test::scratch_dir("session");
  { Session s = navigating(dir / "s.db", 3); }
  const Result<Session> r = Session::resume(dir / "s.db", std::nullopt, "00000000000000aa");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("(no content id, this one 00000000000000aa)"), std::string::npos)
      << r.error();
}

TEST(Session, RefusalsAreJournaledAndReturned) {
  const fs::path dir = tofnav::test::scratch_dir("session");
  Result<Session> s = Session::create(dir / "s.db", writer::setup(), "refusals");
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->start_navigation().ok());
  ToolCheck tools = writer::tools();
  tools.impactor = TrackStatus::lost;
  const auto refused = s->check_tools(tools);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("impactor is lost"), std::string::npos);
  ASSERT_TRUE(s->check_tools(writer::tools()).ok());
  PelvicLandmarks bad = fixtures::typical_landmarks();
  bad.pubic_tubercle_left = bad.pubic_tubercle_right;
  const auto reg = s->register_pelvis(
      *make_registration(LandmarkSource::digitised, bad, {}, {}, HipSide::right));
  ASSERT_FALSE(reg.ok());
  EXPECT_NE(reg.error().find("digitised twice"), std::string::npos) << reg.error();
  EXPECT_FALSE(s->note("resumed", "{}").ok());
  EXPECT_FALSE(s->note("operator", "not json").ok());
  EXPECT_TRUE(s->note("operator", R"({"text":"cup changed to 52 mm"})", 3, 99.0).ok());
  const auto rec = s->record();
  ASSERT_TRUE(rec.ok());
  std::vector<std::string> kinds;
  for (const EventRow& e : rec->events) kinds.push_back(e.kind);
  const std::vector<std::string> want = {"session_created", "navigation_refused",   "tools_refused",
                                         "tools_checked",   "registration_refused", "operator"};
  EXPECT_EQ(kinds, want);
  const auto detail = nlohmann::json::parse(rec->events[4].detail);
  EXPECT_NE(detail["message"].get<std::string>().find("digitised twice"), std::string::npos);
  EXPECT_TRUE(detail.contains("landmarks"));
  // Resume replays around the refusals.
  s = fail("closed");
  Result<Session> r = Session::resume(dir / "s.db");
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->phase(), Phase::pelvic_registration);
  EXPECT_FALSE(r->workflow().registration());
}

TEST(Session, ExportsJsonAndCsv) {
  const fs::path dir = tofnav::test::scratch_dir("session");
  Session s = navigating(dir / "s.db", 40);
  ASSERT_TRUE(s.record_final().ok());
  const auto rec = s.record();
  ASSERT_TRUE(rec.ok());
  ASSERT_TRUE(export_json(*rec, dir / "s.json").ok());
  ASSERT_TRUE(export_csv(*rec, dir / "m.csv", dir / "e.csv").ok());
  const auto j = nlohmann::json::parse(slurp(dir / "s.json"));
  EXPECT_EQ(j["session"]["setup"]["side"], "right");
  EXPECT_EQ(j["events"].size(), rec->events.size());
  ASSERT_EQ(j["measurements"].size(), 40u);
  EXPECT_NEAR(j["measurements"][3]["radiographic_inclination_deg"].get<double>(),
              degrees(writer::inclination(3)), 1e-9);
  EXPECT_TRUE(j["measurements"][36]["radiographic_inclination_deg"].is_null());
  EXPECT_EQ(j["events"][2]["detail"]["source"], "plan");
  const std::string csv = slurp(dir / "m.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 41);
  EXPECT_EQ(csv.substr(0, 19), "seq,frame,t_ms,vali");
  // The lost frame's reason has a ';' and the events' details have commas and quotes: quoted.
  EXPECT_NE(csv.find("impactor lost; showing"), std::string::npos);
  const std::string ev = slurp(dir / "e.csv");
  EXPECT_NE(ev.find("\"{\"\""), std::string::npos);
}

}  // namespace
}  // namespace tofnav::nav

namespace tofnav::nav {
namespace {

/// Poses of a body turning about a point fixed in it and in the reference (pivot or hip).
std::vector<Eigen::Isometry3d> turning_about(const Eigen::Vector3d& in_body,
                                             const Eigen::Vector3d& in_reference, double cone,
                                             int n, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, noise);
  const Eigen::Vector3d shaft = in_body.normalized();
  const Eigen::Vector3d e1 = geometry::any_orthogonal(shaft), e2 = shaft.cross(e1);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    const Eigen::Matrix3d r =
        geometry::so3_exp(cone * (std::cos(2 * t) * e1 + std::sin(3 * t) * e2));
    poses.push_back(geometry::make_rigid(
        r, in_reference - r * in_body + Eigen::Vector3d(g(rng), g(rng), g(rng))));
  }
  return poses;
}

TEST(Session, DigitisedRegistrationWithPivotAndHipCentreReplaysOnResume) {
  const fs::path dir = tofnav::test::scratch_dir("session");
  // Tool check with a real pivot calibration of the pointer (tip 180 mm from its markers).
  ToolCheck tools = writer::tools();
  tools.pivot =
      calibrate_pivot(turning_about({0, -180, 0}, {40, 10, 300}, radians(30), 150, 0.2, 1));
  ASSERT_TRUE(tools.pivot->ok) << tools.pivot->problem;
  // Landmarks digitised: the tip rests 1.5 s on each, 30 Hz, 0.15 mm noise.
  const PelvicLandmarks truth = fixtures::typical_landmarks();
  const std::vector<Eigen::Vector3d> points = {
      truth.asis_right, truth.asis_left, *truth.pubic_tubercle_right, *truth.pubic_tubercle_left};
  LandmarkAcquisition acquisition;
  std::mt19937 rng(2);
  std::normal_distribution<double> g(0, 0.15);
  double t = 0.0;
  std::vector<CapturedLandmark> journaled;
  Result<Session> s = Session::create(dir / "s.db", writer::setup(), "digitised");
  ASSERT_TRUE(s.ok());
  ASSERT_TRUE(s->check_tools(tools).ok());
  for (const Eigen::Vector3d& p : points) {
    for (int k = 0; k < 20; ++k, t += 33)
      acquisition.add({t, p + Eigen::Vector3d(0, 0, 60 - 3 * k), TrackStatus::tracking});
    for (int k = 0; k < 45; ++k, t += 33) {
      const auto step =
          acquisition.add({t, p + Eigen::Vector3d(g(rng), g(rng), g(rng)), TrackStatus::tracking});
      if (step.captured) {
        ASSERT_TRUE(s->landmark_captured(*step.captured).ok());
      }
    }
  }
  ASSERT_TRUE(acquisition.complete());
  // Kinematic hip centre from femoral DRF poses in the reference frame.
  const Eigen::Vector3d hip =
      fixtures::pelvis_to_reference() * fixtures::hip_centre_in_pelvis(HipSide::right);
  const HipCentre centre =
      kinematic_hip_centre(turning_about({0, 0, 330}, hip, radians(30), 200, 0.3, 3));
  ASSERT_TRUE(centre.ok) << centre.problem;
  EXPECT_LT((centre.centre_in_reference - hip).norm(), 2.0);
  const Result<Registration> reg =
      make_registration(LandmarkSource::digitised, acquisition.landmarks(), acquisition.captured(),
                        centre, HipSide::right);
  ASSERT_TRUE(reg.ok());
  ASSERT_TRUE(reg->valid()) << reg->check.findings.front().message;
  EXPECT_NEAR(reg->check.inter_asis, 226.0, 0.5);
  ASSERT_TRUE(s->register_pelvis(*reg).ok());
  s = fail("closed");

  Result<Session> r = Session::resume(dir / "s.db");
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->phase(), Phase::pelvic_registration);
  const Registration& back = *r->workflow().registration();
  EXPECT_EQ(back.source, LandmarkSource::digitised);
  ASSERT_EQ(back.captures.size(), 4u);
  EXPECT_EQ(back.captures[2].period.samples, reg->captures[2].period.samples);
  EXPECT_DOUBLE_EQ(back.captures[2].period.spread, reg->captures[2].period.spread);
  EXPECT_EQ(back.landmarks.asis_left, reg->landmarks.asis_left);
  ASSERT_TRUE(back.hip_centre);
  EXPECT_EQ(back.hip_centre->centre_in_reference, centre.centre_in_reference);
  EXPECT_LT(
      (*back.check.hip_centre_in_pelvis - fixtures::hip_centre_in_pelvis(HipSide::right)).norm(),
      2.5);
  EXPECT_TRUE(r->workflow().tool_check()->pivot->ok);
  EXPECT_NEAR(r->workflow().tool_check()->pivot->rms, tools.pivot->rms, 1e-12);
  const auto rec = r->record();
  ASSERT_TRUE(rec.ok());
  EXPECT_EQ(std::count_if(rec->events.begin(), rec->events.end(),
                          [](const EventRow& e) { return e.kind == "landmark_captured"; }),
            4);
}

}  // namespace
}  // namespace tofnav::nav
