#include "sim/scenes/common.hpp"

#include <cmath>
#include <numbers>

#include "geometry/rotation.hpp"
#include "sim/impactor.hpp"
#include "sim/materials.hpp"
#include "sim/shapes.hpp"

namespace tofnav::sim::scenes {

using Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;

SceneObject table(const Eigen::Vector2d& size, const Eigen::Vector2d& centre, const Material& m) {
  SceneObject o;
  o.name = "table";
  o.parts.push_back({std::make_shared<geometry::Mesh>(box(Vector3d(size.x(), size.y(), 30.0),
                                                          Vector3d(centre.x(), centre.y(), -15.0))),
                     m});
  return o;
}

SceneObject wall(const std::string& name, const Vector3d& size, const Vector3d& centre) {
  SceneObject o;
  o.name = name;
  o.parts.push_back({std::make_shared<geometry::Mesh>(box(size, centre)),
                     Material{0.6, {0.78, 0.78, 0.74}, false}});
  return o;
}

namespace {
double folds(double x, double y) {
  return 6.0 * std::sin(x / 55.0) * std::cos(y / 80.0) + 3.0 * std::sin((x + 2 * y) / 23.0);
}
}  // namespace

SceneObject drape(const Eigen::Vector2d& size) {
  SceneObject o;
  o.name = "drape";
  o.occluder = true;
  o.parts.push_back(
      {std::make_shared<geometry::Mesh>(grid(size.x(), size.y(), static_cast<int>(size.x() / 10),
                                             static_cast<int>(size.y() / 10), folds)),
       with_optics(Material{0.45, {0.25, 0.5, 0.55}, false}, "drape")});
  return o;
}

SceneObject hand(const std::string& name) {
  auto mesh = std::make_shared<geometry::Mesh>();
  append(*mesh, capsule(Vector3d(0, -40, -8), Vector3d(0, -300, -20), 32.0, 24));  // forearm
  append(*mesh, capsule(Vector3d(-18, 0, 0), Vector3d(18, 0, 0), 30.0, 24));       // palm
  for (int f = 0; f < 4; ++f) {
    const double x = -24.0 + 16.0 * f;
    append(*mesh,
           capsule(Vector3d(x, 25, 0), Vector3d(x * 1.1, 95 - 8 * std::abs(f - 1.5), 6), 8.5, 12));
  }
  append(*mesh, capsule(Vector3d(-30, 5, 5), Vector3d(-62, 45, 15), 9.5, 12));  // thumb
  SceneObject o;
  o.name = name;
  o.occluder = true;
  o.parts.push_back({mesh, with_optics(Material{0.65, {0.86, 0.80, 0.62}, false}, "glove")});
  return o;
}

Vector3d axis_around(const Vector3d& v, double tilt, double azimuth) {
  Vector3d e1 = v.cross(Vector3d::UnitZ());
  if (e1.norm() < 1e-6) e1 = geometry::any_orthogonal(v);
  e1.normalize();
  const Vector3d e2 = v.cross(e1);
  return (std::cos(tilt) * v + std::sin(tilt) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2))
      .normalized();
}

Eigen::Isometry3d impactor_pose(const Vector3d& centre, const Vector3d& axis, double spin) {
  const Eigen::Matrix3d r = geometry::rotation_between(Vector3d::UnitZ(), axis) *
                            Eigen::AngleAxisd(spin, Vector3d::UnitZ()).toRotationMatrix();
  return pose_of(r, centre);
}

Eigen::Vector2d r2_sequence(int k) {
  constexpr double a1 = 0.7548776662466927, a2 = 0.5698402909980532;
  double x = 0.5 + a1 * k, y = 0.5 + a2 * k;
  return {x - std::floor(x), y - std::floor(y)};
}

Result<Scene> lab_scene(const SceneRequest& request, const ToFPreset& preset) {
  (void)preset;
  if (request.distance_mm < 150 || request.distance_mm > 5000) {
    return fail("--distance " + std::to_string(request.distance_mm) + ": outside 150..5000 mm");
  }
  if (request.frames < 1) return fail("--frames must be at least 1");
  Scene s;
  s.name = "lab";
  s.ambient.irradiance_w_m2 = kDaylightW_m2;  // a lab with windows (ambient artefact)
  s.frames = request.frames;
  s.fps = preset.fps;
  const ImpactorParams params;
  const double cup_r = params.cup_outer_diameter_mm / 2;
  const Vector3d cup_centre(0, 0, 300);
  const double elevation = 30 * kDeg;
  const Vector3d eye =
      cup_centre + request.distance_mm * Vector3d(0, -std::cos(elevation), std::sin(elevation));
  s.camera.kind = CameraPath::Kind::fixed;
  s.camera.base = Trajectory::fixed(look_at(eye, cup_centre));

  s.objects.push_back(table({1400, 1000}, {0, 250}, Material{0.5, {0.55, 0.55, 0.57}, false}));
  s.objects.push_back(wall("wall", {3000, 40, 2400}, {0, 1500, 900}));

  SceneObject impactor = impactor_object(params);
  impactor.pose.stepwise = true;
  SceneObject stand;
  stand.name = "stand";
  stand.pose.stepwise = true;
  stand.parts.push_back({std::make_shared<geometry::Mesh>(
                             cone(Vector3d(0, 0, -1000), Vector3d(0, 0, 0), 12.0, 12.0, 24)),
                         Material{0.4, {0.3, 0.3, 0.32}, false}});
  const Vector3d line_of_sight = (eye - cup_centre).normalized();
  constexpr int kBlock = 10;
  const double rod = 60.0;
  for (int b = 0; b * kBlock < request.frames; ++b) {
    const Eigen::Vector2d q = r2_sequence(b);
    const double tilt = (15.0 + 55.0 * q.x()) * kDeg;
    const double azimuth = 2 * std::numbers::pi * q.y();
    const Vector3d axis = axis_around(line_of_sight, tilt, azimuth);
    // The clamp is moved between two frames' exposures, half a frame before the block's first
    // frame: no raw capture of that frame (motion artefact) sees the old pose.
    const double t = b == 0 ? s.t_ms(0) : s.t_ms(b * kBlock) - 0.5 * (s.t_ms(1) - s.t_ms(0));
    impactor.pose.add(t, impactor_pose(cup_centre, axis, 0.37 * b));
    stand.pose.add(t, pose_of(Eigen::Matrix3d::Identity(), cup_centre - axis * (cup_r + rod)));
  }
  SceneObject clamp;
  clamp.name = "clamp";
  clamp.parent = "impactor";
  auto clamp_mesh = std::make_shared<geometry::Mesh>();
  append(*clamp_mesh, cone(Vector3d(0, 0, -cup_r + 1), Vector3d(0, 0, -cup_r - rod), 8.0, 8.0, 24));
  append(*clamp_mesh, sphere(15.0, 24),
         Eigen::Isometry3d(Eigen::Translation3d(0, 0, -cup_r - rod)));
  clamp.parts.push_back({clamp_mesh, Material{0.4, {0.3, 0.3, 0.32}, false}});
  s.objects.push_back(std::move(impactor));
  s.objects.push_back(std::move(clamp));
  s.objects.push_back(std::move(stand));
  return s;
}

}  // namespace tofnav::sim::scenes
