// Issue 6 acceptance: the whole navigation workflow on the simulated `thr` scene (pointer pivot,
// landmark digitisation, impactor brought to the planned cup), end to end through the
// pipeline (DRF tracker, markerless impactor tracker) and the journaled session. The angle
// errors are against the simulator's truth and include every stage. pmd-224 runs through the
// ToF distance correction, calibrated as a user would (tests/support/distance_calibration.hpp):
// its uncorrected wiggling (+-12 mm, period 625 mm) moves the pointer 10-13 mm along its rays
// by an amount that changes as the pointer pivots, and no tip calibration survives that.
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib/calibrated_source.hpp"
#include "drf/marker_geometry_io.hpp"
#include "pipeline/navigation_run.hpp"
#include "pipeline/pipeline.hpp"
#include "sim/embedded_data.hpp"
#include "sim/impactor.hpp"
#include "sim/simulator.hpp"
#include "support/data.hpp"
#include "support/distance_calibration.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;

drf::MarkerGeometry tool(const std::string& name) {
  const std::string file = "markers/" + name + ".json";
  auto g = drf::parse_marker_geometry_json(*sim::embedded_data(file), file);
  EXPECT_TRUE(g) << g.error();
  return *g;
}

struct Figures {
  NavigationSummary summary;
  double final_ri_error = 0, final_ra_error = 0;
  /// Distance of each registered landmark from the scene's truth (DRF frame), mm.
  std::vector<double> landmark_errors_mm;
  /// Distance of the pivot-calibrated tip from the pointer's true tip (its geometry's), mm.
  std::optional<double> tip_error_mm;
};

// The registered landmarks against the scene's own (metadata "landmarks_drf_mm"), mm; empty
// without a registration.
std::vector<double> landmark_errors(const NavigationRun& run, const sim::SceneRequest& req) {
  std::vector<double> out;
  const auto& reg = run.session().workflow().registration();
  if (!reg) return out;
  auto scene = sim::build_scene(req);
  EXPECT_TRUE(scene) << scene.error();
  if (!scene) return out;
  const auto truth = nlohmann::json::parse(scene->metadata_json).at("landmarks_drf_mm");
  for (const auto& [name, v] : truth.items()) {
    const auto landmark = nav::landmark_from_name(name);
    const auto measured = landmark ? reg->landmarks.get(*landmark) : std::nullopt;
    EXPECT_TRUE(measured) << name << " not registered";
    if (!measured) continue;
    const Eigen::Vector3d t(v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>());
    out.push_back((*measured - t).norm());
    std::printf("[ thr %s ] landmark %s: %.2f mm from the truth\n", req.preset.c_str(),
                name.c_str(), out.back());
  }
  return out;
}

std::optional<Figures> run_thr(const std::string& preset, bool distance_corrected = false) {
  sim::SceneRequest req;
  req.scene = "thr";
  req.preset = preset;
  req.frames = 560;
  auto source = sim::make_scene_source(req);
  EXPECT_TRUE(source) << source.error();
  if (!source) return std::nullopt;
  if (distance_corrected) {
    calib::RigCalibration calibration;
    calibration.rig = (*source)->info().rig;  // the distance correction only
    calibration.distance = test::simulated_distance_calibration(preset).correction;
    source = calib::with_calibration(std::move(*source), std::move(calibration));
    EXPECT_TRUE(source) << source.error();
    if (!source) return std::nullopt;
  }

  PipelineConfig config;
  config.tools = {tool("pelvic-drf"), tool("pointer")};
  config.reference = "pelvic-drf";
  auto model = pose::build_model(sim::impactor_mesh());
  EXPECT_TRUE(model) << model.error();
  if (!model) return std::nullopt;
  config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  auto pipe = Pipeline::create((*source)->info(), std::move(config));
  EXPECT_TRUE(pipe) << pipe.error();
  if (!pipe) return std::nullopt;

  const fs::path dir = test::scratch_dir("thr_acceptance_" + preset);
  NavigationRunOptions o;
  o.journal = dir / "session.db";
  o.report_dir = dir / "report";
  o.source = "simulator thr " + preset;
  for (const char* s : {"", "-wal", "-shm"}) fs::remove(o.journal.string() + s);
  auto run = NavigationRun::start(o);
  EXPECT_TRUE(run) << run.error();
  if (!run) return std::nullopt;
  while (auto frame = (*source)->next()) {
    if (!*frame) {
      run->frame_error(-1, frame->error());
      continue;
    }
    run->consume(pipe->process(frame->value()));
  }
  const std::vector<double> landmark_errors_mm = landmark_errors(*run, req);
  std::optional<double> tip_error_mm;
  if (const auto& check = run->session().workflow().tool_check(); check && check->pivot) {
    tip_error_mm = (check->pivot->tip_in_marker - *tool("pointer").tip).norm();
    std::printf(
        "[ thr %s ] pivot: tip %.2f mm from the truth (residual %.2f mm, tip sigma %.2f "
        "mm)\n",
        preset.c_str(), *tip_error_mm, check->pivot->rms, check->pivot->tip_sigma);
  }
  auto summary = run->finish();
  EXPECT_TRUE(summary) << summary.error();
  if (!summary) return std::nullopt;
  Figures f;
  f.summary = *summary;
  f.landmark_errors_mm = landmark_errors_mm;
  f.tip_error_mm = tip_error_mm;
  EXPECT_TRUE(summary->final_truth);
  EXPECT_TRUE(summary->navigation_errors);
  if (!summary->final_truth || !summary->navigation_errors) return std::nullopt;
  const nav::CupAngles& a = summary->final->reading.angles;
  f.final_ri_error =
      nav::degrees(a.radiographic_inclination - summary->final_truth->radiographic_inclination);
  f.final_ra_error =
      nav::degrees(a.radiographic_anteversion - summary->final_truth->radiographic_anteversion);
  const AngleErrors& e = *summary->navigation_errors;
  std::printf(
      "[ thr %s ] final RI %.2f RA %.2f deg, error %+.2f / %+.2f deg; navigation (%d current "
      "of %d frames): RI error RMS %.2f max %.2f, RA error RMS %.2f max %.2f deg\n",
      preset.c_str(), nav::degrees(a.radiographic_inclination),
      nav::degrees(a.radiographic_anteversion), f.final_ri_error, f.final_ra_error,
      summary->current_frames, summary->navigation_frames, e.inclination.rms, e.inclination.max,
      e.anteversion.rms, e.anteversion.max);
  return f;
}

TEST(ThrAcceptance, AzureNfov) {
#ifdef TOFNAV_SANITIZED
  GTEST_SKIP() << "560 rendered frames: measured in the normal build";
#endif
  const auto f = run_thr("azure-nfov");
  ASSERT_TRUE(f);
  EXPECT_LE(std::abs(f->final_ri_error), 1.0);
  EXPECT_LE(std::abs(f->final_ra_error), 1.0);
  const AngleErrors& e = *f->summary.navigation_errors;
  EXPECT_LE(e.inclination.rms, 1.5);
  EXPECT_LE(e.anteversion.rms, 1.5);
  EXPECT_LE(e.inclination.max, 3.0);
  EXPECT_LE(e.anteversion.max, 3.0);
  EXPECT_GT(f->summary.current_frames, 60) << "at least 2 s of current readings";
  EXPECT_EQ(f->summary.false_current_frames, 0) << "no reading shown while the cup is hidden";
  // Measured: tip 1.53 mm from the truth (its fit claims 0.19 mm), landmarks 1.1-5.3 mm.
  ASSERT_TRUE(f->tip_error_mm);
  EXPECT_LE(*f->tip_error_mm, 2.5);
  EXPECT_EQ(f->landmark_errors_mm.size(), 4u);
  for (double err : f->landmark_errors_mm) EXPECT_LE(err, 6.5);
}

TEST(ThrAcceptance, Pmd224) {
#ifdef TOFNAV_SANITIZED
  GTEST_SKIP() << "560 rendered frames: measured in the normal build";
#endif
  const auto f = run_thr("pmd-224", /*distance_corrected=*/true);
  ASSERT_TRUE(f);
  const AngleErrors& e = *f->summary.navigation_errors;
  EXPECT_LE(e.inclination.rms, 2.5);
  EXPECT_LE(e.anteversion.rms, 2.5);
  // Measured: tip 3.98 mm from the truth (tip sigma 2.06 mm), landmarks 4.0-6.6 mm.
  ASSERT_TRUE(f->tip_error_mm);
  EXPECT_LE(*f->tip_error_mm, 6.0);
  EXPECT_EQ(f->landmark_errors_mm.size(), 4u);
  for (double err : f->landmark_errors_mm) EXPECT_LE(err, 8.0);
}

}  // namespace
}  // namespace tofnav::pipeline
