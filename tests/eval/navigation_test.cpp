// The navigation jobs' figures (the `phantom` experiment): their summary over jobs checked
// against hand-computed values (errors put in, not measured), the Lewinnek share of cups aligned
// by the display to the plan, and their JSON read back to the same bytes.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "eval/job_codec.hpp"
#include "eval/merge.hpp"
#include "eval/navigation_stats.hpp"
#include "eval/plan_io.hpp"
#include "support/data.hpp"

namespace tofnav::eval {
namespace {

/// A finished job planned at RI 40 / RA 15 whose final reading is off the truth by `di`, `da`.
NavigationFigures finished(double di, double da, double rms_i, double rms_a) {
  NavigationFigures f;
  f.target_inclination_deg = 40, f.target_anteversion_deg = 15;
  f.true_inclination_deg = 40.2, f.true_anteversion_deg = 15.5;
  f.final_inclination_deg = 40.2 + di, f.final_anteversion_deg = 15.5 + da;
  f.rms_inclination_deg = rms_i, f.rms_anteversion_deg = rms_a;
  f.max_inclination_deg = 2 * rms_i, f.max_anteversion_deg = 2 * rms_a;
  f.navigation_frames = 40, f.current_frames = 38, f.false_current_frames = 1;
  return f;
}

TEST(EvalNavigation, TheSummaryCountsACupThatItsErrorPushesOutOfTheZoneAsOutside) {
  const NavigationFigures a = finished(1.0, -0.5, 0.3, 0.1);
  // Displayed 12 deg too steep: aligned to 40 on the display, the cup sits at 28 deg (< 30).
  const NavigationFigures b = finished(12.0, 2.0, 0.4, 0.2);
  NavigationFigures c;
  c.target_inclination_deg = 40, c.target_anteversion_deg = 15;
  c.error = "the stream ended in phase pelvic_registration";
  const NavigationStats s = navigation_stats({{"a", &a}, {"b", &b}, {"c", &c}});
  EXPECT_EQ(s.jobs, 3);
  EXPECT_EQ(s.finished, 2);
  EXPECT_NEAR(s.inclination_deg.mean, 6.5, 1e-9);
  EXPECT_NEAR(s.inclination_deg.sd, std::sqrt(2 * 5.5 * 5.5), 1e-9);
  EXPECT_NEAR(s.anteversion_deg.mean, 0.75, 1e-9);
  EXPECT_NEAR(s.max_abs_inclination_deg, 12.0, 1e-9);
  EXPECT_NEAR(s.max_abs_anteversion_deg, 2.0, 1e-9);
  EXPECT_NEAR(s.rms_inclination_deg, std::sqrt((0.09 + 0.16) / 2), 1e-12);
  EXPECT_NEAR(s.max_anteversion_deg, 0.4, 1e-12);
  EXPECT_EQ(s.false_current_frames, 2);
  EXPECT_NEAR(s.lewinnek_share, 1.0 / 3, 1e-12);  // a inside; b outside; c no record
  ASSERT_EQ(s.unfinished.size(), 1u);
  EXPECT_EQ(s.unfinished[0], "c: the stream ended in phase pelvic_registration");
}

TEST(EvalNavigation, AResultWithNavigationFiguresReadsBackToTheSameBytes) {
  JobResult r;
  r.plan_id = "00000000deadbeef";
  r.spec.id = "phantom-subject-5-s1";
  r.spec.experiment = "phantom";
  r.spec.setting = "subject-5";
  r.spec.atlas_subject = 5;
  r.spec.navigate = true;
  r.frames = {FrameScore{}};
  r.report = {{"frames", 1}};
  r.navigation = finished(1.0 / 3, -2.0 / 7, 0.123456789012, 0.2);
  const std::string text = job_result_json(r);
  auto back = parse_job_result(text, "result.json");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(job_result_json(*back), text);
  ASSERT_TRUE(back->navigation);
  EXPECT_EQ(back->spec.atlas_subject, 5);
  EXPECT_EQ(back->navigation->final_inclination_deg, r.navigation->final_inclination_deg);
  EXPECT_EQ(back->navigation->rms_inclination_deg, 0.123456789012);

  r.navigation->error = "no final record";
  auto failed = parse_job_result(job_result_json(r), "result.json");
  ASSERT_TRUE(failed) << failed.error();
  EXPECT_FALSE(failed->navigation->finished());
  EXPECT_EQ(failed->navigation->error, "no final record");

  std::string bad = text;
  bad.replace(bad.find("\"current_frames\": 38"), 20, "\"current_frames\": -1");
  auto refused = parse_job_result(bad, "result.json");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("result.json: navigation.current_frames: outside"),
            std::string::npos)
      << refused.error();
}

TEST(EvalNavigation, PointerJobsPoolTheirRegistrationErrorsAndReadThemBack) {
  NavigationFigures a = finished(0.2, 0.1, 0.3, 0.1), b = finished(-0.1, 0.4, 0.2, 0.2);
  a.landmarks = b.landmarks = "pointer";
  a.landmark_rms_mm = 1.0, a.landmark_max_mm = 1.5, a.tip_error_mm = 0.3;
  b.landmark_rms_mm = 2.0, b.landmark_max_mm = 3.5, b.tip_error_mm = 0.4;
  // A job whose registration was made but whose navigation made no final record still counts.
  NavigationFigures c;
  c.landmarks = "pointer", c.error = "no final record";
  c.landmark_rms_mm = 3.0, c.landmark_max_mm = 4.0;
  const NavigationStats s = navigation_stats({{"a", &a}, {"b", &b}, {"c", &c}});
  ASSERT_TRUE(s.landmark_rms_mm && s.landmark_max_mm && s.tip_rms_mm);
  EXPECT_NEAR(*s.landmark_rms_mm, std::sqrt((1.0 + 4.0 + 9.0) / 3), 1e-12);
  EXPECT_EQ(*s.landmark_max_mm, 4.0);
  EXPECT_NEAR(*s.tip_rms_mm, std::sqrt((0.09 + 0.16) / 2), 1e-12);
  const NavigationFigures plan = finished(0.2, 0.1, 0.3, 0.1);
  EXPECT_FALSE(navigation_stats({{"plan", &plan}}).landmark_rms_mm);

  for (const NavigationFigures* f : {&a, &c}) {
    const nlohmann::ordered_json j = navigation_json(*f);
    auto back = parse_navigation(nlohmann::json::parse(j.dump()), "navigation");
    ASSERT_TRUE(back) << back.error();
    EXPECT_EQ(navigation_json(*back).dump(), j.dump());
    EXPECT_EQ(back->landmarks, "pointer");
    EXPECT_EQ(back->landmark_max_mm, f->landmark_max_mm);
    EXPECT_EQ(back->tip_error_mm, f->tip_error_mm);
  }
  nlohmann::json bad = nlohmann::json::parse(navigation_json(a).dump());
  bad["registration_error_mm"]["landmarks_rms"] = -1;
  auto refused = parse_navigation(bad, "navigation");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("navigation.registration_error_mm.landmarks_rms: outside"),
            std::string::npos)
      << refused.error();
  bad = nlohmann::json::parse(navigation_json(a).dump());
  bad["landmarks"] = "telepathy";
  EXPECT_FALSE(parse_navigation(bad, "navigation"));
}

TEST(EvalNavigation, AMergeRefusesANavigationJobsResultWithoutItsFigures) {
  const std::filesystem::path dir = test::scratch_dir("no-figures");
  JobSpec j;
  j.id = "phantom-subject-2-s1";
  j.experiment = "phantom";
  j.setting = "subject-2";
  j.scene = "phantom";
  j.frames = 1;
  j.navigate = true;
  const Plan plan = make_plan({"phantom"}, {j});
  const std::filesystem::path file = dir / "jobs" / j.id / "result.json";
  std::filesystem::create_directories(file.parent_path());
  const JobResult r{plan.id,      j,           {FrameScore{}}, nlohmann::ordered_json::object(),
                    std::nullopt, std::nullopt};
  ASSERT_TRUE(write_job_result(r, file));
  auto merged = merge_results(plan, dir);
  ASSERT_FALSE(merged);
  EXPECT_NE(
      merged.error().find("job phantom-subject-2-s1: " + file.string() + ": no navigation figures"),
      std::string::npos)
      << merged.error();
}

}  // namespace
}  // namespace tofnav::eval
