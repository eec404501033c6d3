// Plans: every setting once per seed with unique ids, plan.json read back to the same plan
// (its id checked), jobs.txt one absolute, quoted command per job; job codec round trips.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "eval/experiment.hpp"
#include "eval/job_codec.hpp"
#include "eval/plan_io.hpp"
#include "support/data.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

TEST(EvalPlan, EverySettingRunsOncePerSeedUnderItsOwnId) {
  ExperimentOptions o;
  o.seeds = 3;
  auto jobs = plan_jobs({"distance", "occlusion"}, o);
  ASSERT_TRUE(jobs) << jobs.error();
  EXPECT_EQ(jobs->size(), (7u + 5u) * 3u);  // 300..1200 step 150; 0..60 % step 15
  std::set<std::string> ids;
  for (const JobSpec& j : *jobs) ids.insert(j.id);
  EXPECT_EQ(ids.size(), jobs->size());
  EXPECT_EQ(jobs->front().id, "distance-300mm-s1");
  EXPECT_EQ(jobs->front().distance_mm, 300);
  EXPECT_EQ(jobs->back().id, "occlusion-60pct-s3");
  EXPECT_DOUBLE_EQ(jobs->back().occlusion, 0.6);
  EXPECT_EQ(jobs->back().scene, "occlusion");
}

TEST(EvalPlan, AllIsTheWholeSuiteAndAnUnknownNameIsRefusedNamingTheKnownOnes) {
  auto all = plan_jobs({"all"}, {});
  ASSERT_TRUE(all);
  std::set<std::string> experiments;
  for (const JobSpec& j : *all) experiments.insert(j.experiment);
  EXPECT_EQ(experiments, (std::set<std::string>{"distance", "occlusion", "orientation", "motion",
                                                "sensor", "calibration", "phantom", "real"}))
      << "artefacts renders every ToF artefact: too slow for the default suite, run by name";
  auto bad = plan_jobs({"distanse"}, {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("no experiment 'distanse'"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("occlusion"), std::string::npos) << bad.error();
}

TEST(EvalPlan, TheArtefactsExperimentSweepsBothPresetsEveryArtefactAndScene) {
  ExperimentOptions o;
  o.seeds = 1;
  auto plan = plan_jobs({"artefacts"}, o);
  ASSERT_TRUE(plan) << plan.error();
  ASSERT_EQ(plan->size(), 2u * 3 * 6 + 2);  // presets x scenes x artefact settings, lab 400/1000
  std::set<std::string> settings;
  for (const JobSpec& j : *plan) {
    settings.insert(j.setting);
    EXPECT_EQ(j.correction_frames, j.preset == "pmd-224" ? 20 : 0) << j.id;
    EXPECT_EQ(j.occlusion, j.scene == "occlusion" ? 0.3 : 0.0) << j.id;
  }
  EXPECT_EQ(settings.size(), plan->size());
  for (const char* s : {"azure-nfov-lab700-none", "pmd-224-handheld-multipath",
                        "pmd-224-occlusion-all", "azure-nfov-lab400-all", "azure-nfov-lab1000-all"})
    EXPECT_EQ(settings.count(s), 1u) << s;
  const JobSpec& last = plan->back();
  EXPECT_EQ(last.artefacts, "all");
  EXPECT_EQ(last.distance_mm, 1000);
}

TEST(EvalPlan, BadOptionsAreRefusedBeforeAnyJobIsPlanned) {
  ExperimentOptions o;
  o.artefacts = "multipath,glare";
  auto a = plan_jobs({"distance"}, o);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().find("--artefacts"), std::string::npos) << a.error();
  o = {};
  o.preset = "kinect-v9";
  auto p = plan_jobs({"distance"}, o);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().find("--preset"), std::string::npos) << p.error();
  o = {};
  o.seeds = 0;
  EXPECT_FALSE(plan_jobs({"distance"}, o));
}

TEST(EvalPlan, ThePhantomStudyDigitisesWithThePointerUnlessAskedForAPlan) {
  ExperimentOptions o;  // --seeds not given: one job per subject (each the whole workflow)
  auto pointer = plan_jobs({"phantom"}, o);
  ASSERT_TRUE(pointer) << pointer.error();
  ASSERT_EQ(pointer->size(), 8u);  // the atlas subjects of shared/data
  EXPECT_EQ(pointer->back().id, "phantom-subject-10-s1");
  o.seeds = 2;
  EXPECT_EQ(plan_jobs({"phantom"}, o)->size(), 16u);
  EXPECT_EQ(plan_jobs({"distance"}, {})->size(), 7u * 2);  // the others: 2 seeds by default
  for (const JobSpec& j : *pointer) {
    EXPECT_EQ(j.scene, "thr") << j.id;
    EXPECT_EQ(j.landmarks, "pointer") << j.id;
    EXPECT_EQ(j.frames, 560) << j.id;  // the whole thr workflow
    EXPECT_TRUE(j.navigate) << j.id;
  }
  o.landmarks = "plan";
  auto plan = plan_jobs({"phantom"}, o);
  ASSERT_TRUE(plan) << plan.error();
  EXPECT_EQ(plan->front().scene, "phantom");
  EXPECT_EQ(plan->front().landmarks, "plan");
  EXPECT_EQ(plan->front().frames, 60);
  o.landmarks = "guess";
  auto bad = plan_jobs({"phantom"}, o);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("--landmarks: 'guess'"), std::string::npos) << bad.error();

  // The spec carries it; a spec without it (a plan made before) reads as "plan".
  nlohmann::ordered_json spec = job_spec_json(pointer->front());
  auto back = parse_job_spec(nlohmann::json::parse(spec.dump()), "job");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->landmarks, "pointer");
  spec.erase("landmarks");
  back = parse_job_spec(nlohmann::json::parse(spec.dump()), "job");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->landmarks, "plan");
  spec["landmarks"] = "../x";
  auto refused = parse_job_spec(nlohmann::json::parse(spec.dump()), "job");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("job.landmarks: '../x' is neither plan nor pointer"),
            std::string::npos)
      << refused.error();
}

TEST(EvalPlan, PlanJsonReadsBackToTheSamePlanAndAnEditedOneIsRefused) {
  const fs::path dir = test::scratch_dir("plan");
  ExperimentOptions o;
  o.seeds = 1;
  const Plan plan = make_plan({"sensor"}, *plan_jobs({"sensor"}, o));
  ASSERT_TRUE(write_plan(plan, dir, "/opt/tofnav's bin/tofnav"));
  auto back = read_plan(dir);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->id, plan.id);
  ASSERT_EQ(back->jobs.size(), plan.jobs.size());
  for (std::size_t i = 0; i < plan.jobs.size(); ++i)
    EXPECT_EQ(job_spec_json(back->jobs[i]), job_spec_json(plan.jobs[i]));
  // jobs.txt: one line per job, the binary's path quoted for the shell.
  std::ifstream lines(dir / "jobs.txt");
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "'/opt/tofnav'\\''s bin/tofnav' eval job '" +
                      fs::absolute(dir).lexically_normal().string() + "' '" + plan.jobs[0].id +
                      "'");
  // A hand-edited job (another resolution) no longer matches the plan's id.
  std::ifstream in(dir / "plan.json");
  std::stringstream text;
  text << in.rdbuf();
  std::string edited = text.str();
  const auto at = edited.find("\"resolution_scale\": 0.35");
  ASSERT_NE(at, std::string::npos);
  edited.replace(at, 24, "\"resolution_scale\": 0.36");
  std::ofstream(dir / "plan.json") << edited;
  auto refused = read_plan(dir);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("does not match its jobs"), std::string::npos) << refused.error();
}

TEST(EvalJobCodec, AResultReadsBackToTheSameBytes) {
  JobResult r;
  r.plan_id = "00000000deadbeef";
  r.spec.id = "motion-handheld-s2";
  r.spec.experiment = "motion";
  r.spec.setting = "handheld";
  r.spec.seed = 2;
  FrameScore f;
  f.status = TrackStatus::unverified;
  f.estimate.linear() =
      Eigen::AngleAxisd(0.1234567891234, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  f.estimate.translation() = Eigen::Vector3d(1.0 / 3, -2.0 / 7, 701.123456789);
  r.frames = {f, f};
  r.frames[1].truth = f.estimate;
  r.frames[1].visible_fraction = 0.3;
  r.report = {{"frames", 2}};
  const std::string text = job_result_json(r);
  auto back = parse_job_result(text, "result.json");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(job_result_json(*back), text);
  EXPECT_TRUE(back->frames[1].truth->isApprox(f.estimate, 0.0));
}

TEST(EvalJobCodec, ABadFieldIsNamedWithItsPath) {
  JobResult result;
  result.spec.id = "x";
  result.frames = {FrameScore{}};
  const std::string good = job_result_json(result);
  std::string bad = good;
  bad.replace(bad.find("\"lost\""), 6, "\"gone\"");
  auto r = parse_job_result(bad, "r.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("r.json: frames[0].status: 'gone'"), std::string::npos) << r.error();
  std::string folder = good;
  folder.replace(folder.find("\"id\": \"x\""), 9, "\"id\": \"../x\"");
  auto f = parse_job_result(folder, "r.json");
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().find("is not a folder name"), std::string::npos) << f.error();
}

}  // namespace
}  // namespace tofnav::eval
