#pragma once
// Ray casting of a Scene with Embree 3: one Embree scene per object (its parts are its
// geometries), instanced into a top-level scene whose transforms are updated per frame.
// Rays are cast in packets of 16 (rtcIntersect16); queries are thread-safe after set_state().

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "sim/scene.hpp"

namespace tofnav::sim {

struct Hit {
  float t = 0;      ///< distance along the (unit) ray direction, mm
  int object = -1;  ///< index into Scene::objects, -1 = miss
  int part = -1;
  int face = -1;
  float u = 0, v = 0;  ///< barycentric coordinates in the face (Embree's)
  bool hit() const { return object >= 0; }
};

class Raycaster {
 public:
  static constexpr int kPacket = 16;

  explicit Raycaster(const Scene& scene);
  ~Raycaster();
  Raycaster(Raycaster&&) noexcept;
  Raycaster& operator=(Raycaster&&) noexcept;
  Raycaster(const Raycaster&) = delete;
  Raycaster& operator=(const Raycaster&) = delete;

  /// Poses every object; `enabled` (optional, one per object) hides objects.
  void set_state(const SceneState& state, const std::vector<bool>* enabled = nullptr);

  /// Casts `n` rays from `origin` along unit world directions `dirs` (any n; packets inside).
  void intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs, int n,
                 Hit* hits) const;
  /// The same against object `object` alone, as if nothing else were in the scene.
  void intersect_object(int object, const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs,
                        int n, Hit* hits) const;

  /// Unit face normal of a hit in the world frame (orientation arbitrary: treat two-sided).
  Eigen::Vector3f normal(const Hit& hit) const;
  /// normal() turned against `dir`, towards where a ray along `dir` came from.
  Eigen::Vector3f facing_normal(const Hit& hit, const Eigen::Vector3f& dir) const;
  /// Unit shading normal of a hit in the world frame: the corner normals (faces around a vertex
  /// within 30 deg of the face, area-weighted) interpolated, oriented as normal(); for specular
  /// lobes, which a faceted normal would break into facet flashes.
  Eigen::Vector3f smooth_normal(const Hit& hit) const;
  const Material& material(const Hit& hit) const;
  /// World-frame bounding box of an object at the current state.
  Eigen::AlignedBox3d world_bounds(int object) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Object -> world inverted, one per scene object (for prints evaluated in the object frame).
std::vector<Eigen::Isometry3d> world_to_objects(const SceneState& state);

/// The dark share of a checker print at a hit: the hit point in the object frame, and the
/// footprint of a ray bundle of angular width `ray_angle` (rad) there (grazing incidence widens
/// it, capped at 5x).
double print_dark_fraction(const CheckerPattern& pattern, const Eigen::Isometry3d& world_to_object,
                           const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t,
                           double cos_incidence, double ray_angle);

}  // namespace tofnav::sim
