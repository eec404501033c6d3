// `tofnav eval` as a whole process: a job's report equals `tofnav track --report` on the same
// simulated recording, and a plan run through GNU parallel then merged gives the tables and
// plots of the single-process run (the measured timing columns aside).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/command.hpp"
#include "support/data.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;
const std::string kExe = TOFNAV_EXE;
const std::string kSmall = " --seeds 1 --frames 2 --supersampling 1";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void run(const std::string& command) {
  const test::CommandRun r = test::run_command(command + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.out;
}

nlohmann::json without_timing(nlohmann::json j) {
  j.erase("ms_per_frame");
  if (j.contains("settings"))
    for (auto& s : j["settings"]) s.erase("ms_per_frame");
  return j;
}

/// The CSV without its last two columns (ms_median, ms_p95: measured, so they differ).
std::string without_timing_columns(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    for (int k = 0; k < 2; ++k) line = line.substr(0, line.rfind(','));
    out += line + "\n";
  }
  return out;
}

TEST(EvalCommand, AJobsReportIsTrackReportOnTheSameSimulatedRecording) {
  const fs::path dir = test::scratch_dir("job-vs-track");
  for (const auto& [job, simulate] :
       {std::pair<std::string, std::string>{"distance-750mm-s1", "--scene lab --distance 750"},
        {"motion-handheld-s1", "--scene handheld"}}) {
    const std::string experiment = job.substr(0, job.find('-'));
    run(kExe + " eval plan " + experiment + " --seeds 1 --frames 3 --supersampling 1 -o " +
        (dir / experiment).string());
    run(kExe + " eval job " + (dir / experiment).string() + " " + job);
    const fs::path rec = dir / (job + "-rec"), report = dir / (job + "-report.json");
    run(kExe + " simulate " + simulate + " --frames 3 --supersampling 1 --seed 1 --no-color -o " +
        rec.string());
    run(kExe + " track " + rec.string() + " --report " + report.string());
    const nlohmann::json result =
        nlohmann::json::parse(read(dir / experiment / "jobs" / job / "result.json"));
    const nlohmann::json track = nlohmann::json::parse(read(report));
    EXPECT_EQ(without_timing(result["report"]), without_timing(track)) << job;
    EXPECT_EQ(result["frames"].size(), 3u);
  }
}

TEST(EvalCommand, APlanRunThroughGnuParallelMergesToTheSingleRunsTablesAndPlots) {
  ASSERT_EQ(test::run_command("parallel --version > /dev/null 2>&1").exit_code, 0)
      << "GNU parallel is missing: scripts/bootstrap installs it";
  const fs::path dir = test::scratch_dir("parallel");
  const fs::path single = dir / "single", plan = dir / "plan", merged = dir / "merged";
  const fs::path children = dir / "children";
  run(kExe + " eval distance,motion" + kSmall + " --jobs 1 -o " + single.string());
  // Its jobs two at a time as child processes (`eval job`), as the default on this machine.
  run(kExe + " eval distance,motion" + kSmall + " --jobs 2 -o " + children.string());
  run(kExe + " eval plan distance,motion" + kSmall + " -o " + plan.string());
  // `--sshlogin 2/:` = two job slots on this machine through parallel's remote-login path.
  run("parallel --will-cite --halt now,fail=1 --sshlogin 2/: < " + (plan / "jobs.txt").string());
  run(kExe + " eval merge " + plan.string() + " -o " + merged.string());
  for (const std::string name : {"distance", "motion"}) {
    EXPECT_EQ(without_timing_columns(read(merged / (name + ".csv"))),
              without_timing_columns(read(single / (name + ".csv"))))
        << name;
    EXPECT_EQ(without_timing_columns(read(children / (name + ".csv"))),
              without_timing_columns(read(single / (name + ".csv"))))
        << name;
    EXPECT_EQ(read(children / (name + "-axis.svg")), read(single / (name + "-axis.svg")));
    EXPECT_EQ(without_timing(nlohmann::json::parse(read(merged / (name + ".json")))),
              without_timing(nlohmann::json::parse(read(single / (name + ".json")))));
    // The plots show no timing: the same SVG bytes.
    for (const std::string kind : {"-axis.svg", "-centre.svg", "-recognition.svg"})
      EXPECT_EQ(read(merged / (name + kind)), read(single / (name + kind))) << name << kind;
    EXPECT_TRUE(fs::file_size(merged / (name + "-axis.png")) > 1000);
  }
  const std::string html = read(merged / "report.html");
  EXPECT_NE(html.find("<img src=\"motion-recognition.svg\""), std::string::npos);
  EXPECT_NE(html.find("requirement"), std::string::npos);
}

/// The last line of `text` (navigate --json's summary object).
std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  return t.substr(t.rfind('\n') + 1);
}

/// A phantom job's navigation figures against `tofnav navigate --json` on `tofnav simulate
/// SCENE_ARGS` (subject 5, seed 1, supersampling 1), navigated with `navigate_args` ("PLAN"
/// replaced by a plan of the recording's own landmarks); the job's result.json "navigation".
nlohmann::json phantom_job_against_navigate(const std::string& name, const std::string& landmarks,
                                            const std::string& scene_args, int frames,
                                            const std::string& navigate_args) {
  const fs::path dir = test::scratch_dir(name);
  const fs::path plan = dir / "plan", rec = dir / "rec", plan_file = dir / "landmarks.json";
  const std::string job = "phantom-subject-5-s1";
  run(kExe + " eval plan phantom --seeds 1 --supersampling 1 --landmarks " + landmarks + " -o " +
      plan.string());
  run(kExe + " eval job " + plan.string() + " " + job);
  run(kExe + " simulate " + scene_args + " --atlas-subject 5 --frames " + std::to_string(frames) +
      " --supersampling 1 --seed 1 --no-color -o " + rec.string());
  // The plan navigate takes, made here from the recording's own truth (simulation.json).
  const nlohmann::json meta = nlohmann::json::parse(read(rec / "simulation.json"))["metadata"];
  const nlohmann::json plan_json = {
      {"frame", "reference"},
      {"side", meta["side"]},
      {"landmarks", meta["landmarks_drf_mm"]},
      {"target", {{"radiographic_inclination_deg", 40.0}, {"radiographic_anteversion_deg", 15.0}}}};
  std::ofstream(plan_file) << plan_json.dump();
  std::string args = navigate_args;
  if (const auto at = args.find("PLAN"); at != std::string::npos)
    args.replace(at, 4, plan_file.string());
  const test::CommandRun nav =
      test::run_command(kExe + " navigate " + rec.string() + " " + args + " --session " +
                        (dir / "nav" / "session.db").string() + " --json");
  EXPECT_EQ(nav.exit_code, 0) << nav.out;
  const nlohmann::json summary = nlohmann::json::parse(last_line(nav.out), nullptr, false);
  const nlohmann::json whole = nlohmann::json::parse(read(plan / "jobs" / job / "result.json"));
  const nlohmann::json& result = whole["navigation"];
  EXPECT_TRUE(result.contains("final")) << result.dump();
  EXPECT_TRUE(summary.contains("final")) << nav.out;
  if (!result.contains("final") || !summary.contains("final")) return result;
  // The merge scores a setting's seeds together from every frame's score.
  EXPECT_EQ(whole["frames"].size(), static_cast<std::size_t>(frames));
  for (const char* key : {"final", "final_truth"})
    for (const char* angle : {"radiographic_inclination_deg", "radiographic_anteversion_deg"})
      EXPECT_NEAR(result[key][angle].get<double>(), summary[key][angle].get<double>(), 1e-9)
          << key << " " << angle;
  for (const char* angle : {"radiographic_inclination", "radiographic_anteversion"}) {
    EXPECT_NEAR(result["final_error_deg"][angle].get<double>(),
                summary["final_error_deg"][angle].get<double>(), 1e-9);
    for (const char* stat : {"rms", "max"})
      EXPECT_NEAR(result["navigation_error_deg"][angle][stat].get<double>(),
                  summary["navigation_error_deg"][angle][stat].get<double>(), 1e-9);
  }
  for (const char* key : {"navigation_frames", "current_frames", "false_current_frames"})
    EXPECT_EQ(result[key], summary[key]) << key;
  // The truth is the simulator's cup at the plan (RI 40, RA 15) and the error is small.
  EXPECT_NEAR(summary["final_truth"]["radiographic_inclination_deg"].get<double>(), 40, 0.05);
  EXPECT_LT(std::abs(result["final_error_deg"]["radiographic_inclination"].get<double>()), 2.0);
  EXPECT_GT(result["current_frames"].get<int>(), 30);
  // The plan the job registered, where navigate --plan would take it from (plan jobs only).
  EXPECT_EQ(fs::exists(plan / "jobs" / job / "navigation" / "plan.json"), landmarks == "plan");
  return result;
}

TEST(EvalCommand, APhantomJobsFiguresAreNavigateJsonOnTheSameSimulatedRecording) {
  const nlohmann::json result = phantom_job_against_navigate("phantom-vs-navigate", "plan",
                                                             "--scene phantom", 60, "--plan PLAN");
  EXPECT_FALSE(result.contains("registration_error_mm"));
}

// The default phantom study digitises: the whole thr workflow on the subject, the pelvis
// registered by the pointer, as `navigate` without a plan; its registration scored against
// the scene's landmarks.
TEST(EvalCommand, APointerPhantomJobIsNavigateJsonOnTheThrWorkflow) {
  const nlohmann::json result =
      phantom_job_against_navigate("phantom-pointer-vs-navigate", "pointer", "--scene thr", 560,
                                   "--side right --target-inclination 40 --target-anteversion 15");
  EXPECT_EQ(result.value("landmarks", ""), "pointer");
  ASSERT_TRUE(result.contains("registration_error_mm")) << result.dump();
  const nlohmann::json& r = result["registration_error_mm"];
  EXPECT_GT(r["landmarks_rms"].get<double>(), 0.0);
  EXPECT_LE(r["landmarks_rms"].get<double>(), r["landmarks_max"].get<double>());
  // The landmarks are 80 mm or more apart: within 10 mm, each is the one it is named.
  EXPECT_LT(r["landmarks_max"].get<double>(), 10.0);
  EXPECT_LT(r["tip"].get<double>(), 3.0);
}

TEST(EvalCommand, AJobFailingInItsChildProcessFailsTheRunNamingTheJobAndItsLog) {
  const fs::path dir = test::scratch_dir("child-fails");
  const test::CommandRun r =
      test::run_command(kExe + " eval phantom --data-dir " + (dir / "none").string() +
                        " --jobs 2 -o " + (dir / "out").string() + " 2>&1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("job phantom-subject-"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed (exit 1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pelvis-atlas-jhu"), std::string::npos) << r.out;  // the child's reason
  EXPECT_NE(r.out.find("log.txt"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "report.html"));
  // No job started after the first failed: at most one per slot ran.
  int started = 0;
  for (const auto& e : fs::directory_iterator(dir / "out" / "jobs"))
    started += fs::exists(e.path() / "log.txt") ? 1 : 0;
  EXPECT_LE(started, 2);
}

// pmd-224 (noisy depth) through its distance correction, a hand over the impactor: a detection
// whose turn explains more of the depth but does not verify is refused, not ranked (ranked,
// 4 of 13 verified poses were false: 10 deg off, and one 532 mm / 131 deg off).
TEST(EvalCommand, NoisyDepthUnderAHandGivesNoFalsePose) {
  const fs::path dir = test::scratch_dir("pmd-occlusion");
  run(kExe + " eval plan artefacts --seeds 1 --frames 40 -o " + dir.string());
  const std::string job = "artefacts-pmd-224-occlusion-none-s1";
  run(kExe + " eval job " + dir.string() + " " + job);
  const nlohmann::json report =
      nlohmann::json::parse(read(dir / "jobs" / job / "result.json"))["report"];
  EXPECT_EQ(report["false_pose_rate"].get<double>(), 0.0) << report.dump();
  EXPECT_GT(report["recognition_rate"].get<double>(), 0.1) << report.dump();
}

TEST(EvalCommand, TheSlurmArrayScriptRunsTheTasksLineOfJobsTxt) {
  const fs::path dir = test::scratch_dir("slurm");
  run(kExe + " eval plan motion" + kSmall + " -o " + dir.string());
  const std::string script = std::string(TOFNAV_SOURCE_DIR) + "/scripts/eval-slurm-array";
  // As Slurm would run task 2, and task 1 of a chunk offset by 2 (line 3).
  run("SLURM_ARRAY_TASK_ID=2 " + script + " " + dir.string());
  run("SLURM_ARRAY_TASK_ID=1 " + script + " " + dir.string() + " 2");
  const fs::path jobs = dir / "jobs";
  EXPECT_FALSE(fs::exists(jobs / "motion-fixed-s1" / "result.json"));
  EXPECT_TRUE(fs::exists(jobs / "motion-turning-30dps-s1" / "result.json"));
  EXPECT_TRUE(fs::exists(jobs / "motion-turning-90dps-s1" / "result.json"));
  const test::CommandRun past =
      test::run_command("SLURM_ARRAY_TASK_ID=99 " + script + " " + dir.string() + " 2>&1");
  EXPECT_NE(past.exit_code, 0);
  EXPECT_NE(past.out.find("has no line 99"), std::string::npos) << past.out;
}

/// Column `name` of the CSV row whose setting is `setting`.
double csv_value(const std::string& csv, const std::string& setting, const std::string& name) {
  std::istringstream in(csv);
  std::string header, line, cell;
  std::getline(in, header);
  std::vector<std::string> names;
  std::istringstream h(header);
  while (std::getline(h, cell, ',')) names.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    if (cells.empty() || cells[0] != setting) continue;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return std::stod(cells.at(i));
  }
  ADD_FAILURE() << "no " << name << " of " << setting << " in\n" << csv;
  return 0;
}

TEST(EvalCommand, TheDistanceCorrectedDepthGivesTheSmallerCentreError) {
  const fs::path dir = test::scratch_dir("calibration");
  run(kExe + " eval calibration --seeds 1 --frames 3 --supersampling 1 -o " + dir.string());
  const std::string csv = read(dir / "calibration.csv");
  for (const std::string mm : {"600mm", "1000mm"}) {
    const double raw = csv_value(csv, mm + "-raw", "centre_rms_mm");
    const double corrected = csv_value(csv, mm + "-corrected", "centre_rms_mm");
    EXPECT_LT(corrected, raw) << mm << "\n" << csv;
    EXPECT_EQ(csv_value(csv, mm + "-corrected", "recognition_rate"), 1.0) << csv;
  }
}

/// The lines of a CSV without their last column (the real table's seconds: measured).
std::string without_last_column(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

// `real` end to end on the shared data: every figure within its reference's tolerance (the
// `within` column), the report's table, and the plan's jobs run one by one then merged give the
// single run's table (the seconds aside).
TEST(EvalCommand, TheRealExperimentPutsEveryRealDatasetWithinItsReference) {
  const fs::path single = test::scratch_dir("real-single"), plan = test::scratch_dir("real-plan");
  const std::string data = " --data-dir " + test::data_dir().string();
  run(kExe + " eval real" + data + " -o " + single.string());
  const std::string csv = read(single / "real.csv");
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "dataset,measure,unit,measured,reference,difference,rule,tolerance,within,"
            "source,path,error,seconds");
  std::set<std::string> datasets;
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    datasets.insert(line.substr(0, line.find(',')));
    EXPECT_NE(line.find(",true,"), std::string::npos) << line;
  }
  EXPECT_GE(rows, 20);
  EXPECT_EQ(datasets, (std::set<std::string>{"azure-kinect-charuco-calibration",
                                             "opencv-stereo-chessboard", "pcl-milk-recognition",
                                             "pluslib-tracker-recordings", "uwa-scene-rs1"}));
  EXPECT_NE(read(single / "report.html").find("<h2 id=\"real\">"), std::string::npos);
  run(kExe + " eval plan real" + data + " -o " + plan.string());
  std::istringstream jobs(read(plan / "jobs.txt"));
  while (std::getline(jobs, line)) run(line);
  run(kExe + " eval merge " + plan.string());
  EXPECT_EQ(without_last_column(read(plan / "real.csv")), without_last_column(csv));
}

// Without the data the experiment still runs: each dataset's row names its missing folder.
TEST(EvalCommand, TheRealExperimentWithoutItsDataNamesTheMissingFolders) {
  const fs::path dir = test::scratch_dir("real-nodata");
  const test::CommandRun r = test::run_command(
      kExe + " eval real --data-dir " + (dir / "none").string() + " -o " + dir.string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const std::string missing =
      (dir / "none" / "uwa-scene-rs1").string() + ": no such dataset folder";
  EXPECT_NE(r.out.find(missing), std::string::npos) << r.out;
  EXPECT_NE(read(dir / "real.csv").find(missing), std::string::npos);
}

TEST(EvalCommand, MergeOfABrokenJobFailsNamingTheJobAndItsFile) {
  const fs::path dir = test::scratch_dir("broken");
  run(kExe + " eval plan motion" + kSmall + " -o " + dir.string());
  run(kExe + " eval job " + dir.string() + " motion-fixed-s1");
  const test::CommandRun r = test::run_command(kExe + " eval merge " + dir.string() + " 2>&1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("job motion-turning-30dps-s1: " +
                       (dir / "jobs" / "motion-turning-30dps-s1" / "result.json").string()),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace tofnav::eval
