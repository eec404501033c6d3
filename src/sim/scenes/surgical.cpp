#include "sim/scenes/surgical.hpp"

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "core/json_text.hpp"
#include "geometry/rigid.hpp"
#include "geometry/rotation.hpp"
#include "sim/markers.hpp"
#include "sim/materials.hpp"
#include "sim/scenes/common.hpp"
#include "sim/shapes.hpp"

namespace tofnav::sim::scenes {

using Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;

Vector3d cup_axis_from_radiographic(double ri, double ra, bool right_hip) {
  // RA = asin(a_A), RI = atan2(|a_R|, -a_S)  =>  a = (cos RA sin RI, sin RA, -cos RA cos RI).
  const double lat = std::cos(ra) * std::sin(ri);
  return Vector3d(right_hip ? lat : -lat, std::sin(ra), -std::cos(ra) * std::cos(ri));
}

Result<SurgicalSetup> surgical_setup(const SceneRequest& request) {
  if (request.distance_mm < 300 || request.distance_mm > 3000) {
    return fail("--distance " + std::to_string(request.distance_mm) + ": outside 300..3000 mm");
  }
  auto pelvis = load_pelvis(request.data_dir.empty() ? default_data_dir() : request.data_dir,
                            request.atlas_subject);
  if (!pelvis) return pelvis.take_error();
  SurgicalSetup out;
  out.pelvis = std::move(*pelvis);
  out.atlas_subject = request.atlas_subject;
  const PelvisLandmarks& lm = out.pelvis.landmarks;
  Scene& s = out.scene;
  s.ambient.irradiance_w_m2 = kOrLampW_m2;  // operating lamps on (ambient artefact)
  s.frames = request.frames;

  // Supine on the table: pelvic R -> world +X, A -> world +Z (up), S -> world -Y.
  Eigen::Matrix3d r;
  r.col(0) = Vector3d::UnitX();
  r.col(1) = Vector3d::UnitZ();
  r.col(2) = -Vector3d::UnitY();
  double lowest = 1e300;
  for (const auto& v : out.pelvis.mesh.vertices)
    lowest = std::min(lowest, (r * v.cast<double>()).z());
  out.pelvis_to_world = pose_of(r, Vector3d(0, 0, 25.0 - lowest));  // on a 25 mm gel pad

  s.objects.push_back(table({700, 1900}, {0, 0}, Material{0.4, {0.3, 0.32, 0.35}, false}));
  SceneObject sheet = drape({900, 1600});
  sheet.pose = Trajectory::fixed(pose_of(Eigen::Matrix3d::Identity(), Vector3d(0, 0, 12)));
  s.objects.push_back(std::move(sheet));

  SceneObject bone;
  bone.name = "pelvis";
  bone.parts.push_back({std::make_shared<geometry::Mesh>(out.pelvis.mesh),
                        with_optics(Material{0.75, {0.88, 0.84, 0.74}, false}, "bone")});
  bone.pose = Trajectory::fixed(out.pelvis_to_world);
  s.objects.push_back(std::move(bone));

  // DRF on the right iliac crest, 50 mm behind and above the ASIS, its plate facing
  // anterior-lateral-superior, 85 mm out on its post.
  auto g = marker_geometry("pelvic-drf");
  if (!g) return g.take_error();
  SceneObject drf = marker_array_object(*g, "drf");
  drf.parent = "pelvis";
  const Vector3d crest = lm.asis_right_mm + Vector3d(-12, -35, 45);
  const Vector3d normal = Vector3d(0.35, 0.85, 0.4).normalized();
  const Eigen::Matrix3d dr = geometry::rotation_between(Vector3d::UnitZ(), normal) *
                             Eigen::AngleAxisd(0.6, Vector3d::UnitZ()).toRotationMatrix();
  out.drf_to_pelvis = pose_of(dr, crest + 85.0 * normal);
  drf.pose = Trajectory::fixed(out.drf_to_pelvis);
  s.objects.push_back(std::move(drf));

  out.cup_axis_pelvis =
      cup_axis_from_radiographic(out.inclination_deg * kDeg, out.anteversion_deg * kDeg, true);
  out.target_world = out.pelvis_to_world * (lm.hip_centre_right_mm + Vector3d(-40, 20, 30));
  // The camera stands at the patient's right, up and towards the head, --distance away from
  // the right hip region (the DRF is about 150 mm nearer).
  out.camera_eye_world =
      out.target_world + request.distance_mm * Vector3d(0.55, -0.35, 0.76).normalized();
  return out;
}

std::string surgical_metadata(const SurgicalSetup& setup, const std::string& scene_name) {
  const PelvisLandmarks& lm = setup.pelvis.landmarks;
  const Eigen::Isometry3d pelvis_to_drf = setup.drf_to_pelvis.inverse();
  auto vec = [](const Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j;
  j["scene"] = scene_name;
  j["side"] = "right";
  j["pelvic_frame"] =
      "DESIGN.md: RAS, R = unit(ASIS_r - ASIS_l), S from the ASIS midpoint minus the pubic "
      "symphysis (midpoint of the pubic tubercles), origin at the ASIS midpoint; truth object "
      "'pelvis' poses this frame";
  j["target"] = {{"radiographic_inclination_deg", setup.inclination_deg},
                 {"radiographic_anteversion_deg", setup.anteversion_deg},
                 {"cup_axis_pelvis", vec(setup.cup_axis_pelvis)},
                 {"cup_centre_pelvis_mm", vec(lm.hip_centre_right_mm)}};
  const std::pair<const char*, Vector3d> points[] = {{"asis_right", lm.asis_right_mm},
                                                     {"asis_left", lm.asis_left_mm},
                                                     {"pubic_tubercle_right", lm.pubic_right_mm},
                                                     {"pubic_tubercle_left", lm.pubic_left_mm}};
  for (const auto& [name, p] : points) {
    j["landmarks_pelvis_mm"][name] = vec(p);
    j["landmarks_drf_mm"][name] = vec(pelvis_to_drf * p);
  }
  j["landmark_vertices"] = {
      {"asis_right", lm.asis_right},
      {"asis_left", lm.asis_left},
      {"pubic_tubercle_right", lm.pubic_right},
      {"pubic_tubercle_left", lm.pubic_left},
      {"mesh", "pelvis-atlas-jhu subject " + std::to_string(setup.atlas_subject) +
                   ": right hip, left hip, sacrum vertices concatenated "
                   "in that order"}};
  j["hip_centre_pelvis_mm"] = {{"right", vec(lm.hip_centre_right_mm)},
                               {"left", vec(lm.hip_centre_left_mm)}};
  const auto m = geometry::to_row_major(setup.drf_to_pelvis);
  j["drf_to_pelvis"] = std::vector<double>(m.begin(), m.end());
  return json_text(j);
}

}  // namespace tofnav::sim::scenes
