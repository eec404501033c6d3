#include "sim/pelvis.hpp"

#include <cmath>
#include <vector>

#include "geometry/shape_fit.hpp"
#include "sim/mesh_source.hpp"
#include "sim/shapes.hpp"

namespace tofnav::sim {
namespace {

using Eigen::Vector3d;

struct Frame {
  Vector3d origin, r, a, s;
};

// Pelvic frame from landmarks (DESIGN.md).
Frame pelvic_frame(const Vector3d& asis_r, const Vector3d& asis_l, const Vector3d& pubis) {
  Frame f;
  f.r = (asis_r - asis_l).normalized();
  f.origin = 0.5 * (asis_r + asis_l);
  Vector3d s = f.origin - pubis;
  s -= s.dot(f.r) * f.r;
  f.s = s.normalized();
  f.a = f.s.cross(f.r);
  return f;
}

// The vertex of `range` farthest along `dir` among those with `keep` true.
template <class Keep>
int extreme(const std::vector<Vector3d>& v, std::size_t begin, std::size_t end, const Vector3d& dir,
            Keep keep) {
  int best = -1;
  double best_d = -1e300;
  for (std::size_t i = begin; i < end; ++i) {
    if (!keep(v[i])) continue;
    const double d = v[i].dot(dir);
    if (d > best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

/// The three meshes of the atlas subject appended into `ct`; part i is vertices
/// [part_begin[i], part_begin[i + 1]).
Status load_parts(const std::filesystem::path (&files)[3], geometry::Mesh& ct,
                  std::size_t (&part_begin)[4], std::string& source) {
  for (int i = 0; i < 3; ++i) {
    auto m = load_mesh_file(files[i]);
    if (!m) {
      return fail(m.error() +
                  " (the pelvis needs the shared data's pelvis-atlas-jhu: install tofnav with "
                  "its data, configure with -DTOFNAV_DATA_DIR, or give --data-dir)");
    }
    if (m->faces.empty()) return fail(files[i].string() + ": no triangles");
    append(ct, *m);
    part_begin[i + 1] = ct.vertices.size();
    source += (i ? ", " : "") + files[i].string();
  }
  return ok_status();
}

/// Acetabulum centres: start at the Bell et al. (1990) estimate from the ASIS (of the inter-
/// ASIS width w: 14 % medial, 30 % inferior, 19 % posterior), fit a sphere to the bone
/// surface within 30 mm of it, and keep the fit when it is a plausible socket.
void fit_acetabula(PelvisModel& model, std::size_t r0, std::size_t r1, std::size_t l0,
                   std::size_t l1) {
  PelvisLandmarks& lm = model.landmarks;
  const double w = (lm.asis_right_mm - lm.asis_left_mm).norm();
  for (int side = 0; side < 2; ++side) {
    const Vector3d asis = side == 0 ? lm.asis_right_mm : lm.asis_left_mm;
    const double lateral = side == 0 ? 1.0 : -1.0;  // +R for the right
    Vector3d centre = asis + w * Vector3d(-lateral * 0.14, -0.19, -0.30);
    double radius = 25;
    for (int it = 0; it < 3; ++it) {
      std::vector<Vector3d> near;
      const std::size_t b = side == 0 ? r0 : l0, e = side == 0 ? r1 : l1;
      for (std::size_t i = b; i < e; ++i) {
        const Vector3d p = model.mesh.vertices[i].cast<double>();
        // The socket opens laterally: keep points lateral of the centre.
        if ((p - centre).norm() < 32 && lateral * (p - centre).x() > -5) near.push_back(p);
      }
      if (near.size() < 30) break;
      const geometry::SphereFit fit = geometry::fit_sphere(near);
      if (!fit.ok || fit.sphere.radius < 18 || fit.sphere.radius > 34 ||
          (fit.sphere.center - centre).norm() > 20) {
        break;
      }
      centre = fit.sphere.center;
      radius = fit.sphere.radius;
    }
    (side == 0 ? lm.hip_centre_right_mm : lm.hip_centre_left_mm) = centre;
    (side == 0 ? lm.acetabulum_radius_right_mm : lm.acetabulum_radius_left_mm) = radius;
  }
}

}  // namespace

Result<PelvisModel> load_pelvis(const std::filesystem::path& data_dir, int subject) {
  if (subject < 1 || subject > 999)
    return fail("pelvis atlas subject " + std::to_string(subject) + ": outside 1..999");
  const std::filesystem::path base = data_dir / "pelvis-atlas-jhu";
  const std::string n = std::to_string(subject);
  const std::filesystem::path files[3] = {base / "right" / ("RightHip" + n + "_cpd.vtk"),
                                          base / "left" / ("LeftHip" + n + "_cpd.vtk"),
                                          base / "sacrum" / ("Sacrum" + n + "_cpd.vtk")};
  geometry::Mesh ct;
  std::size_t part_begin[4] = {0, 0, 0, 0};
  PelvisModel model;
  if (Status st = load_parts(files, ct, part_begin, model.source); !st) return st.take_error();
  std::vector<Vector3d> v(ct.vertices.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = ct.vertices[i].cast<double>();
  const std::size_t r0 = part_begin[0], r1 = part_begin[1], l0 = part_begin[1], l1 = part_begin[2];

  // CT frame is LPS-like: anterior = -y, superior = +z, right = -x. Start from those axes and
  // refine: ASIS = most anterior in the upper half of each hip bone, pubic tubercle = most
  // anterior in the lower quarter, measured along the current APP normal.
  Eigen::AlignedBox3d box;
  for (const auto& p : v) box.extend(p);
  Vector3d anterior(0, -1, 0), superior(0, 0, 1);
  int ar = -1, al = -1, pr = -1, pl = -1;
  for (int pass = 0; pass < 3; ++pass) {
    double zlo = 1e300, zhi = -1e300;
    for (std::size_t i = r0; i < l1; ++i) {
      zlo = std::min(zlo, v[i].dot(superior)), zhi = std::max(zhi, v[i].dot(superior));
    }
    const double upper = zlo + 0.55 * (zhi - zlo), lower = zlo + 0.35 * (zhi - zlo);
    auto up = [&](const Vector3d& p) { return p.dot(superior) > upper; };
    auto low = [&](const Vector3d& p) { return p.dot(superior) < lower; };
    ar = extreme(v, r0, r1, anterior, up);
    al = extreme(v, l0, l1, anterior, up);
    pr = extreme(v, r0, r1, anterior, low);
    pl = extreme(v, l0, l1, anterior, low);
    if (ar < 0 || al < 0 || pr < 0 || pl < 0)
      return fail(base.string() + ": cannot find landmarks");
    const Frame f = pelvic_frame(v[ar], v[al], 0.5 * (v[pr] + v[pl]));
    anterior = f.a;
    superior = f.s;
  }
  const Frame f = pelvic_frame(v[ar], v[al], 0.5 * (v[pr] + v[pl]));
  if (f.r.dot(Vector3d(-1, 0, 0)) < 0.5) {
    return fail(base.string() + ": right hip bone is not at -x (not LPS-like as expected)");
  }
  Eigen::Matrix3d rot;
  rot.row(0) = f.r.transpose();
  rot.row(1) = f.a.transpose();
  rot.row(2) = f.s.transpose();
  model.ct_to_pelvis.linear() = rot;
  model.ct_to_pelvis.translation() = -rot * f.origin;
  model.mesh.faces = ct.faces;
  model.mesh.vertices.reserve(v.size());
  for (const auto& p : v) model.mesh.vertices.push_back((model.ct_to_pelvis * p).cast<float>());

  PelvisLandmarks& lm = model.landmarks;
  lm.asis_right = ar, lm.asis_left = al, lm.pubic_right = pr, lm.pubic_left = pl;
  auto at = [&](int i) { return model.mesh.vertices[static_cast<std::size_t>(i)].cast<double>(); };
  lm.asis_right_mm = at(ar), lm.asis_left_mm = at(al);
  lm.pubic_right_mm = at(pr), lm.pubic_left_mm = at(pl);

  fit_acetabula(model, r0, r1, l0, l1);
  return model;
}

}  // namespace tofnav::sim
