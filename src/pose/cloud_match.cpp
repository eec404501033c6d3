#include "pose/cloud_match.hpp"

#include <chrono>

namespace tofnav::pose {
namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Result<CloudMatch> match_cloud(const geometry::Mesh& model, double model_scale,
                               const geometry::Mesh& scene, double scene_scale,
                               const CloudMatchParams& params) {
  CloudMatch m;
  auto t0 = std::chrono::steady_clock::now();
  ModelParams model_params = params.model;
  if (model_params.verify_step_mm == 0) {
    const double step = model_params.sample_step_mm > 0 ? model_params.sample_step_mm
                                                        : default_sample_step(model, model_scale);
    model_params.verify_step_mm = params.verify_step_factor * step;
  }
  auto built = build_model_from_cloud(model, model_scale, model_params, params.viewpoint);
  if (!built) return fail("model: " + built.error());
  m.model = std::move(*built);
  m.model_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  SceneParams sp;
  sp.step_mm = m.model.sample_step_mm;
  sp.normal_radius_mm = params.scene_normal_radius_mm;
  sp.viewpoint = params.viewpoint;
  sp.use_cloud_normals = params.use_cloud_normals;
  auto prepared = prepare_scene(scene, scene_scale, sp);
  if (!prepared) return fail(prepared.error());
  m.scene = std::move(*prepared);
  m.scene_ms = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  m.detection = detect_unorganized(m.model, m.scene, params.detect);
  m.detect_ms = ms_since(t0);
  return m;
}

}  // namespace tofnav::pose
