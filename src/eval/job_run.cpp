#include "eval/job_run.hpp"

#include <cmath>
#include <numbers>

#include "calib/calibrated_source.hpp"
#include "drf/marker_geometry_io.hpp"
#include "eval/distance_correction.hpp"
#include "eval/navigation_job.hpp"
#include "eval/real_dataset.hpp"
#include "eval/scene_changes.hpp"
#include "eval/track_report.hpp"
#include "pipeline/pipeline.hpp"
#include "pose/model.hpp"
#include "sim/embedded_data.hpp"
#include "sim/impactor.hpp"

namespace tofnav::eval {
namespace {

sim::SceneRequest scene_request(const JobSpec& spec, const sim::Artefacts& artefacts) {
  sim::SceneRequest req;
  req.scene = spec.scene;
  req.preset = spec.preset;
  req.distance_mm = spec.distance_mm;
  req.occlusion = spec.occlusion;
  req.frames = spec.frames;
  req.seed = spec.seed;
  req.supersampling = spec.supersampling;
  req.color = false;
  req.artefacts = artefacts;
  req.data_dir = spec.data_dir;
  req.atlas_subject = spec.atlas_subject;
  return req;
}

/// The preset with its depth image `scale` x as wide and high (intrinsics scaled with it).
sim::ToFPreset scaled(sim::ToFPreset p, double scale) {
  if (scale == 1) return p;
  camera::PinholeCamera& d = p.depth;
  const int w = std::max(8, static_cast<int>(std::lround(d.width * scale)));
  const int h = std::max(8, static_cast<int>(std::lround(d.height * scale)));
  const double sx = double(w) / d.width, sy = double(h) / d.height;
  d.fx *= sx, d.cx = (d.cx + 0.5) * sx - 0.5;
  d.fy *= sy, d.cy = (d.cy + 0.5) * sy - 0.5;
  d.width = w, d.height = h;
  return p;
}

}  // namespace

Result<pipeline::Pipeline> job_pipeline(const sensor::SourceInfo& info,
                                        const std::vector<std::string>& tools) {
  pipeline::PipelineConfig config;
  for (const std::string& name : tools) {
    const std::string file = std::string("markers/") + name + ".json";
    const auto text = sim::embedded_data(file);
    if (!text) return fail("no built-in marker geometry data/" + file);
    auto g = drf::parse_marker_geometry_json(*text, "built-in data/" + file);
    if (!g) return g.take_error();
    config.tools.push_back(std::move(*g));
  }
  config.reference = "pelvic-drf";
  auto model = pose::build_model(sim::impactor_mesh());
  if (!model) return fail("built-in impactor model: " + model.error());
  config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  return pipeline::Pipeline::create(info, std::move(config));
}

Result<std::unique_ptr<sim::SimulatedSource>> job_source(const JobSpec& spec) {
  auto artefacts = sim::parse_artefacts(spec.artefacts);
  if (!artefacts) return fail("job " + spec.id + ": artefacts: " + artefacts.error());
  const sim::SceneRequest req = scene_request(spec, *artefacts);
  auto preset = sim::preset(spec.preset);
  if (!preset) return fail("job " + spec.id + ": " + preset.error());
  auto scene = sim::build_scene(req);
  if (!scene) return fail("job " + spec.id + ": " + scene.error());
  if (spec.view_angle_deg >= 0)
    if (Status s = hold_view_angle(*scene, spec.view_angle_deg); !s) return s.take_error();
  if (spec.turn_deg_s > 0)
    if (Status s = turn_impactor(*scene, spec.turn_deg_s); !s) return s.take_error();
  if (spec.resolution_scale <= 0 || spec.resolution_scale > 4)
    return fail("job " + spec.id + ": resolution_scale outside (0, 4]");
  sim::Renderer renderer(std::move(*scene), scaled(*preset, spec.resolution_scale),
                         sim::render_options(req));
  return std::make_unique<sim::SimulatedSource>(std::move(renderer), "eval job " + spec.id);
}

Result<std::unique_ptr<sensor::FrameSource>> job_frames(const JobSpec& spec) {
  auto simulated = job_source(spec);
  if (!simulated) return simulated.take_error();
  std::unique_ptr<sensor::FrameSource> source = std::move(*simulated);
  if (spec.correction_frames == 0) return source;
  auto calibration =
      simulated_distance_correction(spec, source->info().rig, spec.correction_frames);
  if (!calibration) return calibration.take_error();
  auto corrected = calib::with_calibration(std::move(source), std::move(*calibration));
  if (!corrected) return fail("job " + spec.id + ": " + corrected.error());
  return std::move(*corrected);
}

Result<JobOutcome> run_job(const JobSpec& spec, const std::function<void(int, int)>& progress,
                           const std::filesystem::path& folder) {
  if (spec.navigate) return run_navigation_job(spec, folder, progress);
  if (!spec.dataset.empty()) {
    JobOutcome out;
    out.real = measure_real_dataset(spec.dataset, spec.data_dir);
    out.report = nlohmann::ordered_json::object();
    if (progress) progress(1, 1);
    return out;
  }
  auto source = job_frames(spec);
  if (!source) return source.take_error();
  const sensor::SourceInfo& info = (*source)->info();
  auto pipe = job_pipeline(info, {"pelvic-drf", "femoral-drf", "pointer"});
  if (!pipe) return fail("job " + spec.id + ": " + pipe.error());
  JobOutcome out;
  while (auto next = (*source)->next()) {
    if (!next->ok()) return fail("job " + spec.id + ": " + next->error());
    const pipeline::FrameResult f = pipe->process(next->value());
    ++out.tally.frames;
    tally_frame(pipe->config().reference, next->value(), f, out.tally);
    if (progress) progress(out.tally.frames, spec.frames);
  }
  out.report = track_report_json(out.tally.evaluation.report(), out.tally, pipe->config().tools,
                                 pipe->config().reference);
  return out;
}

}  // namespace tofnav::eval
