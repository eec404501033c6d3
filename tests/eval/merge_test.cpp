// The merge of a plan's job results: the frames of a setting's seeds scored together (checked
// against errors built into the frames), and hostile folders (a missing, truncated, foreign or
// misplaced result) refused with an error naming the job and its file.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "eval/job_codec.hpp"
#include "eval/merge.hpp"
#include "eval/plan_io.hpp"
#include "eval/tables.hpp"
#include "support/data.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

/// A tracked frame whose estimate is `axis_deg` off the truth's axis and `centre_mm` off its
/// centre (independent of the scoring code: the errors are put in, not computed).
FrameScore scored_frame(int index, double axis_deg, double centre_mm, double visible = 0.8) {
  FrameScore f;
  f.index = index;
  f.status = TrackStatus::tracking;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(10, -20, 700);
  f.truth = truth;
  f.estimate = truth;
  f.estimate.linear() = Eigen::AngleAxisd(axis_deg * kDeg, Eigen::Vector3d::UnitX()).matrix();
  f.estimate.translation() += Eigen::Vector3d(0, centre_mm, 0);
  f.visible_fraction = visible;
  f.ms = 5;
  return f;
}

JobSpec spec(const std::string& id, const std::string& setting, double x, int frames) {
  JobSpec s;
  s.id = id;
  s.experiment = "distance";
  s.setting = setting;
  s.x = x;
  s.frames = frames;
  return s;
}

struct Fixture {
  fs::path dir;
  Plan plan;
};

/// Two seeds of 600mm (axis errors 1, 2 and 3, 4 deg) and one of 900mm (a lost frame, a false
/// pose 20 deg off, one correct at 0.5 deg).
Fixture write_fixture(const std::string& name) {
  Fixture f;
  f.dir = test::scratch_dir(name);
  f.plan = make_plan({"distance"}, {spec("distance-600mm-s1", "600mm", 600, 2),
                                    spec("distance-600mm-s2", "600mm", 600, 2),
                                    spec("distance-900mm-s1", "900mm", 900, 3)});
  EXPECT_TRUE(write_plan(f.plan, f.dir, "/usr/bin/tofnav"));
  FrameScore lost = scored_frame(0, 0, 0);
  lost.status = TrackStatus::lost;
  const std::vector<std::vector<FrameScore>> frames = {
      {scored_frame(0, 1, 1), scored_frame(1, 2, 2)},
      {scored_frame(0, 3, 3), scored_frame(1, 4, 4)},
      {lost, scored_frame(1, 20, 1), scored_frame(2, 0.5, 1)}};
  for (std::size_t i = 0; i < f.plan.jobs.size(); ++i) {
    fs::create_directories(f.dir / "jobs" / f.plan.jobs[i].id);
    const JobResult r{f.plan.id,    f.plan.jobs[i], frames[i], nlohmann::ordered_json::object(),
                      std::nullopt, std::nullopt};
    EXPECT_TRUE(write_job_result(r, f.dir / "jobs" / f.plan.jobs[i].id / "result.json"));
  }
  return f;
}

TEST(EvalMerge, PoolsTheFramesOfASettingsSeedsIntoOneEvaluation) {
  const Fixture f = write_fixture("pool");
  auto stats = merge_results(f.plan, f.dir);
  ASSERT_TRUE(stats) << stats.error();
  ASSERT_EQ(stats->size(), 1u);
  const ExperimentStats& e = stats->front();
  ASSERT_EQ(e.settings.size(), 2u);
  const SettingStats& s600 = e.settings[0];
  EXPECT_EQ(s600.setting, "600mm");
  EXPECT_EQ(s600.jobs, 2);
  EXPECT_EQ(s600.frames, 4);
  EXPECT_NEAR(s600.axis_deg.mean, 2.5, 1e-9);                 // (1 + 2 + 3 + 4) / 4
  EXPECT_NEAR(s600.axis_deg.rms, std::sqrt(30.0 / 4), 1e-9);  // 1 + 4 + 9 + 16
  EXPECT_NEAR(s600.axis_deg.sd, std::sqrt(5.0 / 3), 1e-9);    // n - 1
  EXPECT_NEAR(s600.axis_deg.max, 4, 1e-9);
  EXPECT_NEAR(s600.centre_mm.mean, 2.5, 1e-9);
  EXPECT_NEAR(s600.recognition_rate, 1.0, 1e-12);
  const SettingStats& s900 = e.settings[1];
  EXPECT_EQ(s900.verified, 2);
  EXPECT_NEAR(s900.recognition_rate, 1.0 / 3, 1e-12);  // one correct of three visible frames
  EXPECT_NEAR(s900.false_pose_rate, 0.5, 1e-12);       // 20 deg > 5 deg: one of two verified
}

TEST(EvalMerge, TablesOfTheSameResultsAreTheSameBytes) {
  const Fixture f = write_fixture("bytes");
  const std::string a = stats_csv(merge_results(f.plan, f.dir)->front());
  const std::string b = stats_csv(merge_results(f.plan, f.dir)->front());
  EXPECT_EQ(a, b);
  EXPECT_NE(a.find("\n600mm,600,2,4,4,4,1,0,2.5,"), std::string::npos) << a;
}

void expect_error(const Fixture& f, const std::string& job, const std::string& words) {
  auto stats = merge_results(f.plan, f.dir);
  ASSERT_FALSE(stats);
  const std::string file = (f.dir / "jobs" / job / "result.json").string();
  EXPECT_NE(stats.error().find("job " + job), std::string::npos) << stats.error();
  EXPECT_NE(stats.error().find(file), std::string::npos) << stats.error();
  EXPECT_NE(stats.error().find(words), std::string::npos) << stats.error();
}

TEST(EvalMerge, AMissingResultIsNamed) {
  const Fixture f = write_fixture("missing");
  fs::remove(f.dir / "jobs" / "distance-600mm-s2" / "result.json");
  expect_error(f, "distance-600mm-s2", "cannot open");
}

TEST(EvalMerge, ATruncatedResultIsNamed) {
  const Fixture f = write_fixture("truncated");
  const fs::path file = f.dir / "jobs" / "distance-900mm-s1" / "result.json";
  fs::resize_file(file, fs::file_size(file) / 2);
  expect_error(f, "distance-900mm-s1", "not valid JSON");
}

TEST(EvalMerge, AResultOfAnotherPlanIsNamed) {
  const Fixture f = write_fixture("foreign");
  const Fixture other = write_fixture("foreign-other");
  JobResult r = *read_job_result(other.dir / "jobs" / "distance-600mm-s1" / "result.json");
  r.plan_id = "0123456789abcdef";
  ASSERT_TRUE(write_job_result(r, f.dir / "jobs" / "distance-600mm-s1" / "result.json"));
  expect_error(f, "distance-600mm-s1", "belongs to plan 0123456789abcdef");
}

TEST(EvalMerge, AResultCopiedIntoAnotherJobsFolderIsNamed) {
  const Fixture f = write_fixture("misplaced");
  fs::copy_file(f.dir / "jobs" / "distance-600mm-s1" / "result.json",
                f.dir / "jobs" / "distance-600mm-s2" / "result.json",
                fs::copy_options::overwrite_existing);
  expect_error(f, "distance-600mm-s2", "is the result of job distance-600mm-s1");
}

TEST(EvalMerge, AResultWithFewerFramesThanPlannedIsNamed) {
  const Fixture f = write_fixture("short");
  const fs::path file = f.dir / "jobs" / "distance-900mm-s1" / "result.json";
  JobResult r = *read_job_result(file);
  r.frames.pop_back();
  ASSERT_TRUE(write_job_result(r, file));
  expect_error(f, "distance-900mm-s1", "2 frames, the plan has 3");
}

TEST(EvalMerge, AForeignFileIsNamedWithItsFormat) {
  const Fixture f = write_fixture("format");
  std::ofstream(f.dir / "jobs" / "distance-600mm-s1" / "result.json")
      << R"({"format": "tofnav-recording", "version": 1})";
  expect_error(f, "distance-600mm-s1", "format 'tofnav-recording' is not tofnav-eval-job");
}

}  // namespace
}  // namespace tofnav::eval
