// Scene and model preparation for unorganised clouds: PCA normals, voxel sampling, models
// from meshes, oriented points or bare points.
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "pose/unorganized.hpp"

namespace tofnav::pose {
namespace {

using Eigen::Vector3f;

/// Per voxel of size `step`, the point nearest the voxel centre (indices, ascending).
std::vector<std::uint32_t> voxel_sample(const std::vector<Vector3f>& points, float step) {
  std::unordered_map<std::int64_t, std::pair<std::uint32_t, float>> best;
  best.reserve(points.size() / 4 + 16);
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    const Eigen::Array3f cell = (points[i].array() / step).floor();
    const float d = (points[i] - ((cell + 0.5f) * step).matrix()).squaredNorm();
    const auto q = [&](int k) { return static_cast<std::int64_t>(cell[k]) + 1048576; };
    const std::int64_t key = (q(0) << 42) | (q(1) << 21) | q(2);
    auto [it, inserted] = best.try_emplace(key, i, d);
    if (!inserted && d < it->second.second) it->second = {i, d};
  }
  std::vector<std::uint32_t> kept;
  kept.reserve(best.size());
  for (const auto& entry : best) kept.push_back(entry.second.first);
  std::sort(kept.begin(), kept.end());
  return kept;
}

geometry::Mesh scaled_finite(const geometry::Mesh& cloud, double scale) {
  geometry::Mesh out;
  const bool normals = cloud.normals.size() == cloud.vertices.size();
  std::vector<std::int32_t> remap(cloud.vertices.size(), -1);
  for (std::size_t i = 0; i < cloud.vertices.size(); ++i) {
    if (!cloud.vertices[i].allFinite()) continue;
    remap[i] = static_cast<std::int32_t>(out.vertices.size());
    out.vertices.push_back(cloud.vertices[i] * float(scale));
    if (normals) out.normals.push_back(cloud.normals[i]);
  }
  for (const auto& f : cloud.faces) {
    bool valid = true;
    std::array<std::int32_t, 3> g{};
    for (int k = 0; k < 3; ++k) {
      valid = valid && f[k] >= 0 && std::size_t(f[k]) < remap.size() && remap[f[k]] >= 0;
      if (valid) g[k] = remap[f[k]];
    }
    if (valid) out.faces.push_back(g);
  }
  return out;
}

}  // namespace

std::vector<Vector3f> pca_normals(const PointIndex& index, const std::vector<Vector3f>& at,
                                  double radius_mm, const Vector3f& viewpoint,
                                  int min_neighbours) {
  std::vector<Vector3f> normals(at.size(), Vector3f::Zero());
  std::vector<std::pair<std::uint32_t, float>> found;
  const auto& points = index.points();
  for (std::size_t i = 0; i < at.size(); ++i) {
    index.within(at[i], float(radius_mm), found);
    if (int(found.size()) < min_neighbours) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& [j, d] : found) mean += points[j].cast<double>();
    mean /= double(found.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& [j, d] : found) {
      const Eigen::Vector3d e = points[j].cast<double>() - mean;
      cov += e * e.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Vector3f n = eig.eigenvectors().col(0).cast<float>();  // smallest eigenvalue
    if (n.dot(viewpoint - at[i]) < 0) n = -n;
    normals[i] = n;
  }
  return normals;
}

Result<Scene> prepare_scene(const geometry::Mesh& cloud, double scale, const SceneParams& params) {
  if (!(scale > 0) || !(params.step_mm > 0) || params.normal_radius_mm < 0) {
    return fail("scene: scale and step_mm must be positive, normal_radius_mm >= 0");
  }
  geometry::Mesh finite = scaled_finite(cloud, scale);
  if (finite.vertices.size() < 10) {
    return fail("scene: only " + std::to_string(finite.vertices.size()) +
                " finite points (need at least 10)");
  }
  Scene scene;
  scene.viewpoint = params.viewpoint;
  const auto kept = voxel_sample(finite.vertices, float(params.step_mm));
  std::vector<Vector3f> sampled;
  sampled.reserve(kept.size());
  for (std::uint32_t i : kept) sampled.push_back(finite.vertices[i]);
  std::vector<Vector3f> normals;
  if (params.use_cloud_normals && finite.has_normals()) {
    for (std::uint32_t i : kept) {
      Vector3f n = finite.normals[i];
      const float len = n.norm();
      n = len > 0 && std::isfinite(len) ? Vector3f(n / len) : Vector3f::Zero();
      if (n.dot(params.viewpoint - finite.vertices[i]) < 0) n = -n;
      normals.push_back(n);
    }
    scene.full = PointIndex(std::move(finite.vertices));
  } else {
    scene.full = PointIndex(std::move(finite.vertices));
    const double radius =
        params.normal_radius_mm > 0 ? params.normal_radius_mm : 2.0 * params.step_mm;
    normals = pca_normals(scene.full, sampled, radius, params.viewpoint);
  }
  for (std::size_t i = 0; i < sampled.size(); ++i) {
    if (normals[i].squaredNorm() < 0.5f) continue;
    scene.points.push_back(sampled[i]);
    scene.normals.push_back(normals[i]);
  }
  if (scene.points.size() < 10) return fail("scene: fewer than 10 points with a normal");
  scene.sampled = PointIndex(scene.points);
  return scene;
}

Result<Model> build_model_from_cloud(const geometry::Mesh& cloud, double scale,
                                     const ModelParams& params, const Vector3f& viewpoint) {
  if (!(scale > 0)) return fail("model: scale must be positive");
  geometry::Mesh mesh = scaled_finite(cloud, scale);
  if (mesh.vertices.size() < 3) return fail("model: fewer than 3 finite points");
  if (!mesh.faces.empty()) {
    if (mesh.has_normals()) {
      // Winding against the stored normals: flip the faces when most disagree.
      int agree = 0, disagree = 0;
      for (const auto& f : mesh.faces) {
        const Vector3f& a = mesh.vertices[f[0]];
        const Vector3f n = (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a);
        const Vector3f s = mesh.normals[f[0]] + mesh.normals[f[1]] + mesh.normals[f[2]];
        (n.dot(s) >= 0 ? agree : disagree) += 1;
      }
      if (disagree > agree) {
        for (auto& f : mesh.faces) std::swap(f[1], f[2]);
      }
    }
    return build_model(mesh, params);
  }
  if (!mesh.has_normals()) {
    Eigen::AlignedBox3f box;
    for (const Vector3f& p : mesh.vertices) box.extend(p);
    const double step = params.sample_step_mm > 0
                            ? params.sample_step_mm
                            : std::clamp(double(box.diagonal().norm()) / 100.0, 2.0, 8.0);
    const PointIndex index(mesh.vertices);
    mesh.normals = pca_normals(index, mesh.vertices, 2.0 * step, viewpoint);
  }
  return build_model_from_points(mesh.vertices, mesh.normals, params);
}

}  // namespace tofnav::pose
