// The `real` experiment (eval/real_dataset.hpp): every real dataset's job run on the shared
// data, its figures checked against the published references written out here from the files
// (left_intrinsics.yml, intrinsics.yml, calib.yml, PLUS's results.xml, the PROVENANCE.md
// criteria) with the
// tolerances of the datasets' own tests; and hostile inputs: a missing data folder (kept as each
// job's error, merged into the table), a damaged or foreign result.json (refused by the merge,
// naming the file).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "eval/job_codec.hpp"
#include "eval/job_run.hpp"
#include "eval/merge.hpp"
#include "eval/plan_io.hpp"
#include "eval/real_tables.hpp"
#include "support/data.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

std::vector<JobSpec> real_jobs(const fs::path& data_dir) {
  ExperimentOptions o;
  o.seeds = 3;  // deterministic: one job per dataset whatever --seeds says
  o.data_dir = data_dir;
  auto jobs = plan_jobs({"real"}, o);
  EXPECT_TRUE(jobs.ok()) << jobs.error();
  return jobs.ok() ? *jobs : std::vector<JobSpec>{};
}

/// The measures of a dataset by name.
std::map<std::string, RealMeasure> by_name(const RealFigures& f) {
  std::map<std::string, RealMeasure> m;
  for (const RealMeasure& x : f.measures) m[x.measure] = x;
  return m;
}

double rel(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

/// Every measure within its tolerance, and the key figures checked here against the
/// references written out by hand (not read by the code under test).
void check_figures(const RealFigures& f) {
  for (const RealMeasure& m : f.measures) EXPECT_TRUE(m.within()) << f.dataset << " " << m.measure;
  auto m = by_name(f);
  if (f.dataset == "pcl-milk-recognition") {
    EXPECT_LE(m.at("rotation_error").measured, 2.0);  // truth: identity (issue 4: 2 deg, 2 mm)
    EXPECT_LE(m.at("translation_error").measured, 2.0);
    EXPECT_GE(m.at("share_within_2mm").measured, 0.95);
  } else if (f.dataset == "uwa-scene-rs1") {  // the README's criterion as the test bounds it
    EXPECT_GE(m.at("share_within_2mm").measured, 0.35);
    EXPECT_GE(m.at("share_within_1mm").measured, 0.25);
    EXPECT_LE(m.at("inlier_rms").measured, 1.0);
    EXPECT_LE(std::abs(m.at("front_offset").measured), 0.3);
  } else if (f.dataset == "opencv-stereo-chessboard") {
    EXPECT_DOUBLE_EQ(m.at("left_fx").reference, 535.91573396163199);  // left_intrinsics.yml
    EXPECT_LT(rel(m.at("left_fx").measured, 535.91573396163199), 0.005);
    EXPECT_LT(rel(m.at("left_cx").measured, 342.28315473308373), 0.005);
    EXPECT_LT(rel(m.at("left_cy").measured, 235.57082909788173), 0.005);
    EXPECT_NEAR(m.at("left_reprojection_rms").measured, 0.39259098975581364, 0.01);
    EXPECT_LT(rel(m.at("stereo_f").measured, 534.80326845051309), 0.005);  // intrinsics.yml
    EXPECT_LT(rel(m.at("stereo_right_cy").measured, 242.05324573376600), 0.005);
  } else if (f.dataset == "azure-kinect-charuco-calibration") {  // calibration/calib.yml
    EXPECT_LT(rel(m.at("colour_fx").measured, 1960.9524356097959), 0.01);
    EXPECT_LT(rel(m.at("colour_fy").measured, 1960.9397679431374), 0.01);
    EXPECT_LT(rel(m.at("colour_cx").measured, 2053.0513940692376), 0.01);
    EXPECT_LT(rel(m.at("colour_cy").measured, 1556.1975992628666), 0.01);
    EXPECT_LT(m.at("colour_reprojection_rms").measured, 2.0);
  } else if (f.dataset == "pluslib-tracker-recordings") {
    // PhantomRegistrationLandmarkDetection.results.xml: Error 0.198046; the test's bounds.
    EXPECT_DOUBLE_EQ(m.at("registration_fre").reference, 0.198046);
    EXPECT_LT(m.at("registration_fre").measured, 0.5);
    EXPECT_LE(m.at("translation_difference").measured, 0.5);
    EXPECT_LE(m.at("largest_landmark_difference").measured, 0.5);
  } else {
    ADD_FAILURE() << "a dataset this test does not check: " << f.dataset;
  }
}

TEST(EvalReal, EveryDatasetsFiguresAgreeWithItsPublishedReference) {
  const std::vector<JobSpec> jobs = real_jobs(test::data_dir());
  ASSERT_EQ(jobs.size(), 5u);
  for (const JobSpec& job : jobs) {
    EXPECT_EQ(job.id, "real-" + job.dataset + "-s1");
    auto out = run_job(job);
    ASSERT_TRUE(out.ok()) << out.error();
    ASSERT_TRUE(out->real.has_value());
    const RealFigures& f = *out->real;
    ASSERT_EQ(f.error, "") << job.id;
    EXPECT_EQ(f.path, (test::data_dir() / job.dataset).string());
    EXPECT_GE(f.measures.size(), 3u) << job.id;
    check_figures(f);
  }
}

/// `jobs` run into `dir` as `tofnav eval job` does, under `plan`.
void run_into(const Plan& plan, const fs::path& dir) {
  for (const JobSpec& job : plan.jobs) {
    auto out = run_job(job);
    ASSERT_TRUE(out.ok()) << out.error();
    fs::create_directories(dir / "jobs" / job.id);
    const JobResult r{plan.id, job, {}, out->report, std::nullopt, out->real};
    ASSERT_TRUE(write_job_result(r, dir / "jobs" / job.id / "result.json"));
  }
}

TEST(EvalReal, AMissingDataFolderIsEachJobsErrorNamingThePathAndStillMerges) {
  const fs::path dir = test::scratch_dir("real-missing");
  const fs::path nowhere = dir / "no-data";
  const Plan plan = make_plan({"real"}, real_jobs(nowhere));
  ASSERT_TRUE(write_plan(plan, dir, "/usr/bin/tofnav"));
  run_into(plan, dir);
  auto stats = merge_results(plan, dir);
  ASSERT_TRUE(stats.ok()) << stats.error();
  ASSERT_EQ(stats->size(), 1u);
  const ExperimentStats& e = stats->front();
  ASSERT_EQ(e.real.size(), 5u);
  for (const RealFigures& f : e.real) {
    EXPECT_TRUE(f.measures.empty());
    EXPECT_NE(f.error.find((nowhere / f.dataset).string() + ": no such dataset folder"),
              std::string::npos)
        << f.error;
  }
  const std::string csv = real_csv(e);
  EXPECT_NE(
      csv.find("pcl-milk-recognition,,,,,,,,false,," + (nowhere / "pcl-milk-recognition").string()),
      std::string::npos)
      << csv;
  EXPECT_NE(real_html(e).find("not measured: "), std::string::npos);
}

TEST(EvalReal, TheMergeRefusesADamagedOrForeignRealResultNamingTheFile) {
  const fs::path dir = test::scratch_dir("real-damaged");
  const Plan plan = make_plan({"real"}, real_jobs(dir / "no-data"));
  ASSERT_TRUE(write_plan(plan, dir, "/usr/bin/tofnav"));
  run_into(plan, dir);
  const JobSpec& job = plan.jobs.front();
  const fs::path file = dir / "jobs" / job.id / "result.json";
  const auto merged_error = [&] {
    auto s = merge_results(plan, dir);
    return s.ok() ? std::string("merged") : s.error();
  };
  {  // truncated
    std::ofstream(file, std::ios::trunc) << "{\"format\": \"tofnav-eval-job\", \"ver";
  }
  EXPECT_NE(merged_error().find("job " + job.id + ": " + file.string() + ": not valid JSON"),
            std::string::npos)
      << merged_error();
  {  // a result without the dataset's figures
    const JobResult r{plan.id,      job,         {}, nlohmann::ordered_json::object(),
                      std::nullopt, std::nullopt};
    ASSERT_TRUE(write_job_result(r, file));
  }
  EXPECT_NE(merged_error().find(file.string() + ": no figures of dataset " + job.dataset),
            std::string::npos)
      << merged_error();
  {  // an unknown tolerance rule
    RealFigures f;
    f.dataset = job.dataset;
    f.measures.push_back({"fx", "px", 1, 1, ToleranceRule::absolute, 0, "x"});
    const JobResult r{plan.id, job, {}, nlohmann::ordered_json::object(), std::nullopt, f};
    std::string text = job_result_json(r);
    const auto at = text.find("\"abs\"");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 5, "\"about\"");
    std::ofstream(file, std::ios::trunc) << text;
  }
  EXPECT_NE(merged_error().find(file.string() + ": real.measures[0].rule: 'about'"),
            std::string::npos)
      << merged_error();
}

TEST(EvalReal, ToleranceRulesJudgeTheDifference) {
  using R = ToleranceRule;
  EXPECT_TRUE((RealMeasure{"a", "mm", 1.5, 1, R::absolute, 0.5, ""}.within()));
  EXPECT_FALSE((RealMeasure{"a", "mm", 0.4, 1, R::absolute, 0.5, ""}.within()));
  EXPECT_TRUE((RealMeasure{"a", "px", 504, 500, R::relative, 0.01, ""}.within()));
  EXPECT_FALSE((RealMeasure{"a", "px", 506, 500, R::relative, 0.01, ""}.within()));
  EXPECT_TRUE((RealMeasure{"a", "", 0.4, 0.378, R::at_least, 0.35, ""}.within()));
  EXPECT_FALSE((RealMeasure{"a", "", 0.3, 0.378, R::at_least, 0.35, ""}.within()));
  EXPECT_TRUE((RealMeasure{"a", "", 0.9, 1, R::at_most, 1, ""}.within()));
  EXPECT_FALSE((RealMeasure{"a", "", 1.1, 1, R::at_most, 1, ""}.within()));
}

}  // namespace
}  // namespace tofnav::eval
