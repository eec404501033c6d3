#include "sim/raycaster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>

#include "sim/shapes.hpp"

namespace tofnav::sim {

struct Raycaster::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> object_scenes;                                  // per object
  std::vector<RTCGeometry> instances;                                   // per object
  std::vector<std::vector<std::vector<Eigen::Vector3f>>> face_normals;  // [object][part][face]
  // [object][part][3 face + corner]: shading normals at the face corners
  std::vector<std::vector<std::vector<Eigen::Vector3f>>> corner_normals;
  std::vector<std::vector<Material>> materials;  // [object][part]
  std::vector<Eigen::AlignedBox3d> local_bounds;
  std::vector<Eigen::Isometry3f> object_to_world;
  std::vector<Eigen::Isometry3f> world_to_object;

  ~Impl() {
    for (auto g : instances) rtcReleaseGeometry(g);
    for (auto s : object_scenes) rtcReleaseScene(s);
    if (top) rtcReleaseScene(top);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void check_device(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) {
    throw std::runtime_error(std::string("embree: ") + what + ": error " + std::to_string(e));
  }
}

// Corner normals of a mesh: per face corner, the area-weighted normals of the faces that share
// the vertex and lie within 30 deg of the face (sign-aligned), normalised.
std::vector<Eigen::Vector3f> corner_normals(const geometry::Mesh& mesh,
                                            const std::vector<Eigen::Vector3f>& unit) {
  std::vector<std::vector<std::uint32_t>> faces_at(mesh.vertices.size());
  std::vector<Eigen::Vector3f> weighted(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& face = mesh.faces[f];
    for (int k = 0; k < 3; ++k) {
      faces_at[static_cast<std::size_t>(face[k])].push_back(static_cast<std::uint32_t>(f));
    }
    weighted[f] = (mesh.vertices[face[1]] - mesh.vertices[face[0]])
                      .cross(mesh.vertices[face[2]] - mesh.vertices[face[0]]);
  }
  const float crease = std::cos(30.0f * 3.14159265f / 180.0f);
  std::vector<Eigen::Vector3f> out(3 * mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (const std::uint32_t g : faces_at[static_cast<std::size_t>(mesh.faces[f][k])]) {
        const float c = unit[g].dot(unit[f]);
        if (std::abs(c) >= crease) sum += (c < 0 ? -1.0f : 1.0f) * weighted[g];
      }
      const float len = sum.norm();
      out[3 * f + static_cast<std::size_t>(k)] = len > 0 ? Eigen::Vector3f(sum / len) : unit[f];
    }
  }
  return out;
}

// Casts up to 16 rays from one origin through `scene`; fills t/part/face and instance id.
void cast_packet(RTCScene scene, const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs, int n,
                 Hit* hits, int fixed_object) {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    const bool v = i < n;
    valid[i] = v ? -1 : 0;
    const Eigen::Vector3f d = v ? dirs[i] : Eigen::Vector3f::UnitZ();
    rh.ray.org_x[i] = origin.x();
    rh.ray.org_y[i] = origin.y();
    rh.ray.org_z[i] = origin.z();
    rh.ray.dir_x[i] = d.x();
    rh.ray.dir_y[i] = d.y();
    rh.ray.dir_z[i] = d.z();
    rh.ray.tnear[i] = 0.0f;
    rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, scene, &context, &rh);
  for (int i = 0; i < n; ++i) {
    Hit& h = hits[i];
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      h = Hit{};
      continue;
    }
    h.t = rh.ray.tfar[i];
    h.u = rh.hit.u[i];
    h.v = rh.hit.v[i];
    h.part = static_cast<int>(rh.hit.geomID[i]);
    h.face = static_cast<int>(rh.hit.primID[i]);
    h.object = fixed_object >= 0 ? fixed_object : static_cast<int>(rh.hit.instID[0][i]);
  }
}

}  // namespace

Raycaster::Raycaster(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.device = rtcNewDevice(nullptr);
  if (!m.device) throw std::runtime_error("embree: cannot create a device");
  m.top = rtcNewScene(m.device);
  rtcSetSceneFlags(m.top, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(m.top, RTC_BUILD_QUALITY_LOW);
  const std::size_t n = scene.objects.size();
  m.face_normals.resize(n);
  m.corner_normals.resize(n);
  m.materials.resize(n);
  m.local_bounds.resize(n);
  m.object_to_world.assign(n, Eigen::Isometry3f::Identity());
  m.world_to_object.assign(n, Eigen::Isometry3f::Identity());
  for (std::size_t o = 0; o < n; ++o) {
    const SceneObject& object = scene.objects[o];
    RTCScene s = rtcNewScene(m.device);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    for (std::size_t p = 0; p < object.parts.size(); ++p) {
      const Part& part = object.parts[p];
      m.materials[o].push_back(part.material);
      m.face_normals[o].emplace_back();
      m.corner_normals[o].emplace_back();
      if (!part.mesh || part.mesh->faces.empty()) continue;
      const geometry::Mesh& mesh = *part.mesh;
      m.local_bounds[o].extend(bounds(mesh));
      RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                            RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                            mesh.vertices.size()));
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        v[3 * i] = mesh.vertices[i].x();
        v[3 * i + 1] = mesh.vertices[i].y();
        v[3 * i + 2] = mesh.vertices[i].z();
      }
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.faces.size()));
      auto& normals = m.face_normals[o].back();
      normals.reserve(mesh.faces.size());
      for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
        const auto& face = mesh.faces[f];
        for (int k = 0; k < 3; ++k) {
          if (face[k] < 0 || static_cast<std::size_t>(face[k]) >= mesh.vertices.size()) {
            rtcReleaseGeometry(g);
            rtcReleaseScene(s);
            throw std::invalid_argument("scene object " + object.name + ": face " +
                                        std::to_string(f) + " indexes a missing vertex");
          }
          idx[3 * f + k] = static_cast<unsigned>(face[k]);
        }
        const Eigen::Vector3f a = mesh.vertices[face[0]], b = mesh.vertices[face[1]],
                              c = mesh.vertices[face[2]];
        Eigen::Vector3f nrm = (b - a).cross(c - a);
        const float len = nrm.norm();
        normals.push_back(len > 0 ? Eigen::Vector3f(nrm / len) : Eigen::Vector3f::UnitZ());
      }
      m.corner_normals[o].back() = corner_normals(mesh, normals);
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(s, g, static_cast<unsigned>(p));
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(s);
    m.object_scenes.push_back(s);
    RTCGeometry inst = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, s);
    rtcSetGeometryTimeStepCount(inst, 1);
    const Eigen::Matrix<float, 3, 4> identity = Eigen::Matrix<float, 3, 4>::Identity();
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity.data());
    rtcCommitGeometry(inst);
    rtcAttachGeometryByID(m.top, inst, static_cast<unsigned>(o));
    m.instances.push_back(inst);
  }
  rtcCommitScene(m.top);
  check_device(m.device, "building the scene");
}

Raycaster::~Raycaster() = default;
Raycaster::Raycaster(Raycaster&&) noexcept = default;
Raycaster& Raycaster::operator=(Raycaster&&) noexcept = default;

void Raycaster::set_state(const SceneState& state, const std::vector<bool>* enabled) {
  Impl& m = *impl_;
  for (std::size_t o = 0; o < m.instances.size(); ++o) {
    const Eigen::Isometry3f t = state.object_to_world.at(o).cast<float>();
    m.object_to_world[o] = t;
    m.world_to_object[o] = t.inverse();
    Eigen::Matrix<float, 3, 4> xfm = t.matrix().topRows<3>();
    rtcSetGeometryTransform(m.instances[o], 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm.data());
    const bool on = !enabled || (*enabled)[o];
    if (on) {
      rtcEnableGeometry(m.instances[o]);
    } else {
      rtcDisableGeometry(m.instances[o]);
    }
    rtcCommitGeometry(m.instances[o]);
  }
  rtcCommitScene(m.top);
  check_device(m.device, "updating poses");
}

void Raycaster::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs, int n,
                          Hit* hits) const {
  for (int i = 0; i < n; i += kPacket) {
    cast_packet(impl_->top, origin, dirs + i, std::min(kPacket, n - i), hits + i, -1);
  }
}

void Raycaster::intersect_object(int object, const Eigen::Vector3f& origin,
                                 const Eigen::Vector3f* dirs, int n, Hit* hits) const {
  const Eigen::Isometry3f& w2o = impl_->world_to_object.at(static_cast<std::size_t>(object));
  const Eigen::Vector3f local_origin = w2o * origin;
  Eigen::Vector3f local[kPacket];
  for (int i = 0; i < n; i += kPacket) {
    const int m = std::min(kPacket, n - i);
    for (int k = 0; k < m; ++k) local[k] = w2o.linear() * dirs[i + k];
    cast_packet(impl_->object_scenes[static_cast<std::size_t>(object)], local_origin, local, m,
                hits + i, object);
  }
}

Eigen::Vector3f Raycaster::normal(const Hit& hit) const {
  const auto o = static_cast<std::size_t>(hit.object);
  return impl_->object_to_world[o].linear() * impl_->face_normals[o][static_cast<std::size_t>(
                                                  hit.part)][static_cast<std::size_t>(hit.face)];
}

Eigen::Vector3f Raycaster::facing_normal(const Hit& hit, const Eigen::Vector3f& dir) const {
  const Eigen::Vector3f n = normal(hit);
  return n.dot(dir) > 0 ? Eigen::Vector3f(-n) : n;
}

Eigen::Vector3f Raycaster::smooth_normal(const Hit& hit) const {
  const auto o = static_cast<std::size_t>(hit.object), p = static_cast<std::size_t>(hit.part);
  const auto f = static_cast<std::size_t>(hit.face);
  const Eigen::Vector3f* c = &impl_->corner_normals[o][p][3 * f];
  Eigen::Vector3f n = (1.0f - hit.u - hit.v) * c[0] + hit.u * c[1] + hit.v * c[2];
  if (n.dot(impl_->face_normals[o][p][f]) < 0) n = -n;
  const float len = n.norm();
  return impl_->object_to_world[o].linear() *
         (len > 0 ? Eigen::Vector3f(n / len) : impl_->face_normals[o][p][f]);
}

const Material& Raycaster::material(const Hit& hit) const {
  return impl_->materials[static_cast<std::size_t>(hit.object)][static_cast<std::size_t>(hit.part)];
}

Eigen::AlignedBox3d Raycaster::world_bounds(int object) const {
  const auto o = static_cast<std::size_t>(object);
  const Eigen::AlignedBox3d& b = impl_->local_bounds[o];
  Eigen::AlignedBox3d out;
  if (b.isEmpty()) return out;
  const Eigen::Isometry3d t = impl_->object_to_world[o].cast<double>();
  for (int i = 0; i < 8; ++i)
    out.extend(t * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)));
  return out;
}

std::vector<Eigen::Isometry3d> world_to_objects(const SceneState& state) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(state.object_to_world.size());
  for (const auto& t : state.object_to_world) out.push_back(t.inverse());
  return out;
}

double print_dark_fraction(const CheckerPattern& pattern, const Eigen::Isometry3d& world_to_object,
                           const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float t,
                           double cos_incidence, double ray_angle) {
  const Eigen::Vector3d p = world_to_object * (origin + t * dir).cast<double>();
  const double footprint = t * ray_angle / std::max(std::abs(cos_incidence), 0.2);
  return pattern.dark_fraction(p.x(), p.y(), footprint);
}

}  // namespace tofnav::sim
