// `phantom`: the navigation part of the thr workflow on one pelvis atlas subject
// (SceneRequest::atlas_subject), for the simulated phantom study (`tofnav eval phantom`):
// the surgical setup and fixed camera of `thr`, the impactor shown at the hip (tool check,
// 0-300 ms), brought in 22 deg off the target (approach 400-900 ms), turned to the target
// (adjust 900-1300 ms: RI 40, RA 15, right hip) and held. No pointer: the landmarks are the
// scene's own (metadata "landmarks_drf_mm"), registered as a plan (`navigate --plan`). 60
// frames (2 s) at 30 Hz cover it; more frames hold longer. Phases: "setup",
// "navigation:approach", "navigation:adjust", "navigation:hold".
#include "sim/impactor.hpp"
#include "sim/scene_registry.hpp"
#include "sim/scenes/thr_workflow.hpp"

namespace tofnav::sim::scenes {
namespace {

Result<Scene> phantom_scene(const SceneRequest& request, const ToFPreset& preset) {
  auto setup = surgical_setup(request);
  if (!setup) return setup.take_error();
  ThrStage st;
  st.scene = std::move(setup->scene);
  st.setup = std::move(*setup);
  Scene& s = st.scene;
  s.name = "phantom";
  s.fps = preset.fps;
  s.camera.kind = CameraPath::Kind::fixed;
  s.camera.base = Trajectory::fixed(look_at(st.setup.camera_eye_world, st.setup.target_world));

  const Eigen::Vector3d& centre = st.setup.pelvis.landmarks.hip_centre_right_mm;
  const Eigen::Vector3d& axis = st.setup.cup_axis_pelvis;
  const Eigen::Vector3d wrong = st.wrong_axis();
  s.phases = {{0, "setup"},
              {400, "navigation:approach"},
              {900, "navigation:adjust"},
              {1300, "navigation:hold"}};
  SceneObject impactor = impactor_object();
  impactor.pose.add(0, st.impactor_at(centre, axis));
  impactor.pose.add(300, st.impactor_at(centre, axis));
  impactor.pose.add(900, st.impactor_at(centre + 40 * wrong, wrong));
  impactor.pose.add(1300, st.impactor_at(centre, axis));
  impactor.pose.add(2000, st.impactor_at(centre, axis));
  s.objects.push_back(std::move(impactor));
  s.objects.push_back(impactor_grip());
  s.metadata_json = surgical_metadata(st.setup, s.name);
  return std::move(st.scene);
}

const bool registered = register_scene(
    {"phantom",
     "the thr workflow's navigation on one atlas subject (--atlas-subject), landmarks as a plan",
     phantom_scene});

}  // namespace
}  // namespace tofnav::sim::scenes
