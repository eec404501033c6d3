#include "model/cup_frame.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "geometry/ransac.hpp"
#include "model/triangle_bvh.hpp"

namespace tofnav::model {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct Moments {
  double area = 0;
  Vector3d centroid = Vector3d::Zero();
  Matrix3d covariance = Matrix3d::Zero();
};

Vector3d vertex(const geometry::Mesh& m, std::int32_t i) {
  return m.vertices[static_cast<std::size_t>(i)].cast<double>();
}

/// Area, centroid and covariance of the surface: per triangle (a, b, c) of area A,
/// int x x^T dA = A / 12 (a a^T + b b^T + c c^T + s s^T), s = a + b + c.
Moments surface_moments(const geometry::Mesh& mesh) {
  Moments m;
  Vector3d first = Vector3d::Zero();
  Matrix3d second = Matrix3d::Zero();
  for (const auto& f : mesh.faces) {
    const Vector3d a = vertex(mesh, f[0]), b = vertex(mesh, f[1]), c = vertex(mesh, f[2]);
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const Vector3d s = a + b + c;
    m.area += area;
    first += area * s / 3.0;
    second += area / 12.0 *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (m.area > 0) {
    m.centroid = first / m.area;
    m.covariance = second / m.area - m.centroid * m.centroid.transpose();
  }
  return m;
}

/// The principal axis whose variance stands apart from the other two (the axis of a body of
/// revolution: the largest for a long instrument, the smallest for a flat one).
Vector3d distinct_axis(const Matrix3d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(covariance);
  const Vector3d l = eig.eigenvalues();  // ascending
  return (l[2] - l[1] >= l[1] - l[0] ? eig.eigenvectors().col(2) : eig.eigenvectors().col(0))
      .normalized();
}

std::vector<Vector3d> surface_samples(const geometry::Mesh& mesh, int n, std::uint64_t seed) {
  std::vector<double> cumulative;
  double total = 0;
  for (const auto& f : mesh.faces) {
    const Vector3d a = vertex(mesh, f[0]);
    cumulative.push_back(total +=
                         0.5 * (vertex(mesh, f[1]) - a).cross(vertex(mesh, f[2]) - a).norm());
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<Vector3d> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n && total > 0; ++i) {
    const auto k = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), uni(rng) * total) -
            cumulative.begin(),
        mesh.faces.size() - 1);
    const auto& f = mesh.faces[k];
    double u = uni(rng), v = uni(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Vector3d a = vertex(mesh, f[0]);
    out.push_back(a + u * (vertex(mesh, f[1]) - a) + v * (vertex(mesh, f[2]) - a));
  }
  return out;
}

struct CupFit {
  geometry::SphereFit fit;
  int samples = 0;   ///< samples on the sphere
  int vertices = 0;  ///< vertices on the sphere (the refit's)
};

/// The sphere holding the most of `points`; of two concentric ones (a cup's outer and inner
/// dome) the larger.
geometry::RansacSphere cup_sphere(const std::vector<Vector3d>& points, const FrameParams& p) {
  geometry::RansacParams rp;
  rp.threshold = p.sphere_threshold_mm;
  rp.max_iterations = 2000;
  rp.seed = p.seed;
  geometry::RansacSphere best =
      geometry::ransac_sphere(points, rp, p.min_cup_radius_mm, p.max_cup_radius_mm);
  if (!best.fit.ok) return best;
  std::vector<std::uint8_t> used(points.size(), 0);
  for (int i : best.inliers) used[static_cast<std::size_t>(i)] = 1;
  std::vector<Vector3d> rest;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!used[i]) rest.push_back(points[i]);
  const geometry::RansacSphere other =
      geometry::ransac_sphere(rest, rp, p.min_cup_radius_mm, p.max_cup_radius_mm);
  const bool concentric =
      other.fit.ok &&
      (other.fit.sphere.center - best.fit.sphere.center).norm() <= 2 * p.sphere_threshold_mm;
  if (concentric && other.fit.sphere.radius > best.fit.sphere.radius &&
      other.inliers.size() * 2 >= best.inliers.size()) {
    return other;
  }
  return best;
}

/// The cup sphere among the samples within [t_lo, t_hi] along the axis, refitted on the
/// mesh vertices on it.
CupFit fit_cup(const geometry::Mesh& mesh, const std::vector<Vector3d>& samples,
               const Vector3d& origin, const Vector3d& axis, double t_lo, double t_hi,
               const FrameParams& p) {
  std::vector<Vector3d> region;
  for (const Vector3d& s : samples) {
    const double t = (s - origin).dot(axis);
    if (t >= t_lo && t <= t_hi) region.push_back(s);
  }
  CupFit out;
  const geometry::RansacSphere r = cup_sphere(region, p);
  if (!r.fit.ok) return out;
  out.samples = static_cast<int>(r.inliers.size());
  std::vector<Vector3d> on;
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const Vector3d v = vertex(mesh, f[k]);
      if (std::abs(r.fit.sphere.signed_distance(v)) <= p.sphere_threshold_mm) on.push_back(v);
    }
  std::sort(on.begin(), on.end(), [](const Vector3d& a, const Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  on.erase(std::unique(on.begin(), on.end()), on.end());
  out.fit = r.fit;
  if (on.size() >= 10) {
    const geometry::SphereFit refit = geometry::fit_sphere(on);
    if (refit.ok) out.fit = refit;
    out.vertices = static_cast<int>(on.size());
  }
  return out;
}

/// 95th percentile over axial slices of the spread of the outline's radius around the axis, in
/// the model frame: rays cast from outside towards the axis in `sectors` directions per slice
/// (at heights offset off the round figures a mesh's rings sit at). -1 when no slice has a hit.
double asymmetry(const geometry::Mesh& mesh, const Eigen::Isometry3d& to_model,
                 const FrameParams& p) {
  geometry::Mesh moved = mesh;
  transform_mesh(moved, to_model);
  Eigen::AlignedBox3d box;
  for (const auto& f : moved.faces)
    for (int k = 0; k < 3; ++k) box.extend(vertex(moved, f[k]));
  const double far =
      2.0 * box.min().head<2>().cwiseAbs().cwiseMax(box.max().head<2>().cwiseAbs()).norm() + 1.0;
  const TriangleBvh bvh(moved.vertices, moved.faces);
  constexpr double kOffset = 0.381966;  // a golden-ratio share of a slice, of a sector
  std::vector<double> spreads;
  for (double z = box.min().z() + kOffset * p.slice_mm; z < box.max().z(); z += p.slice_mm) {
    double lo = 1e300, hi = -1e300;
    int hits = 0;
    for (int s = 0; s < p.sectors; ++s) {
      const double phi = 2 * std::numbers::pi * (s + kOffset) / p.sectors;
      const Vector3d out(std::cos(phi), std::sin(phi), 0);
      const double t = bvh.first_hit(Vector3d(0, 0, z) + far * out, -out);
      const double r = t < 0 ? 0.0 : far - t;  // a miss: nothing there, radius 0
      hits += t >= 0;
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    if (hits > 0) spreads.push_back(hi - lo);
  }
  if (spreads.empty()) return -1;
  std::sort(spreads.begin(), spreads.end());
  return spreads[static_cast<std::size_t>(0.95 * double(spreads.size() - 1) + 0.5)];
}

/// The spin about Z, which a symmetric model leaves free, fixed by the mesh itself: its first
/// vertex off the axis (by more than 1 mm) on +X. The same mesh moved anywhere is then moved
/// back to the same place.
Eigen::Isometry3d canonical_spin(const geometry::Mesh& mesh, const Eigen::Isometry3d& to_model) {
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const Vector3d p = to_model * v.cast<double>();
    if (std::hypot(p.x(), p.y()) > 1.0) {
      return Eigen::AngleAxisd(-std::atan2(p.y(), p.x()), Vector3d::UnitZ()) * to_model;
    }
  }
  return to_model;
}

}  // namespace

FrameCheck check_frame(const geometry::Mesh& mesh, const FrameHints& hints,
                       const FrameParams& params) {
  FrameCheck c;
  const Moments m = surface_moments(mesh);
  if (!(m.area > 0)) return c;
  c.axis_given = hints.axis.has_value() && hints.axis->norm() > 0;
  Vector3d axis = c.axis_given ? hints.axis->normalized() : distinct_axis(m.covariance);
  double t_min = 1e300, t_max = -1e300;
  for (const auto& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      const double t = (vertex(mesh, f[k]) - m.centroid).dot(axis);
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
    }
  c.length_mm = t_max - t_min;
  const double reach = params.end_share * c.length_mm;
  const std::vector<Vector3d> samples = surface_samples(mesh, params.samples, params.seed);
  const CupFit low = fit_cup(mesh, samples, m.centroid, axis, t_min, t_min + reach, params);
  const CupFit high = fit_cup(mesh, samples, m.centroid, axis, t_max - reach, t_max, params);
  const bool at_high = high.samples > low.samples;
  const CupFit& cup = at_high ? high : low;
  if (cup.fit.ok && cup.samples >= params.min_cup_share * params.samples) {
    c.cup_found = true;
    c.cup = cup.fit.sphere;
    c.cup_rms_mm = cup.fit.rms;
    c.cup_vertices = cup.vertices;
    // +Z from the cup towards the far end (a hand-set axis is taken as given).
    if (!c.axis_given && at_high) axis = -axis;
  }
  c.axis = axis;
  c.centre_given = hints.cup_centre.has_value();
  c.frame_known = c.centre_given || c.cup_found;
  c.centre = c.centre_given ? *hints.cup_centre : c.cup_found ? c.cup.center : m.centroid;
  c.axis_angle_deg = std::acos(std::clamp(axis.z(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  c.centre_offset_mm = c.centre.norm();
  const Vector3d d = c.centre - m.centroid;
  c.centre_off_axis_mm = (d - d.dot(axis) * axis).norm();
  c.mesh_to_model =
      canonical_spin(mesh, Eigen::Quaterniond::FromTwoVectors(axis, Vector3d::UnitZ()) *
                               Eigen::Translation3d(-c.centre));
  c.asymmetry_mm = asymmetry(mesh, c.mesh_to_model, params);
  c.symmetric = c.asymmetry_mm >= 0 && c.asymmetry_mm <= params.symmetric_tolerance_mm;
  c.frame_ok = c.frame_known && c.centre_offset_mm <= params.centre_tolerance_mm &&
               c.axis_angle_deg <= params.axis_tolerance_deg;
  return c;
}

void transform_mesh(geometry::Mesh& mesh, const Eigen::Isometry3d& transform) {
  const Eigen::Matrix3d r = transform.rotation();
  for (Eigen::Vector3f& v : mesh.vertices) v = (transform * v.cast<double>()).cast<float>();
  for (Eigen::Vector3f& n : mesh.normals) n = (r * n.cast<double>()).cast<float>();
}

}  // namespace tofnav::model
