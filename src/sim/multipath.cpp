#include "sim/multipath.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sim/rng.hpp"
#include "sim/visibility.hpp"

namespace tofnav::sim {
namespace {

constexpr double kOffsetMm = 0.05;  // secondary rays start this far off the surface
// A grid point lends its G to pixels facing within acos(this) of it: G is the light falling on
// the surface from its hemisphere, which turns with the surface (a bar's flank sees the wall
// behind it, its front does not).
constexpr float kSameFacing = 0.97f;

// Grid positions along one axis: lo, lo + step, ..., the last clamped to hi.
std::vector<int> grid_positions(int lo, int hi, int step) {
  std::vector<int> out;
  for (int p = lo;; p += step) {
    out.push_back(std::min(p, hi));
    if (p >= hi) break;
  }
  return out;
}

// Cell and fraction of pixel p among grid positions (lo, lo + step, ..., hi): the last cell
// whose start is <= p, at most the last but one.
std::pair<int, double> locate(const std::vector<int>& pos, int step, int p) {
  if (pos.size() < 2) return {0, 0.0};
  const int last = static_cast<int>(pos.size()) - 2;
  const int i = std::clamp((p - pos.front()) / step, 0, last);
  const double a = pos[static_cast<std::size_t>(i)], b = pos[static_cast<std::size_t>(i + 1)];
  return {i, std::clamp((p - a) / (b - a), 0.0, 1.0)};
}

double diffuse_albedo(const Material& m, bool optics) {
  if (m.retro_reflective) return 0.0;  // returns its light to the source, not to P2
  return optics && m.optics.diffuse_albedo >= 0 ? m.optics.diffuse_albedo : m.tof_albedo;
}

// G of the surface point seen along `dir` from `origin` (hit `h`).
IndirectRatio point_ratio(const IndirectField::Request& q, const Eigen::Vector3f& origin,
                          const Eigen::Vector3f& dir, const Hit& h, std::uint64_t cell) {
  const Raycaster& rc = *q.raycaster;
  const Eigen::Vector3f n2 = rc.facing_normal(h, dir);
  const double d2 = h.t;
  const Eigen::Vector3f p2 = origin + h.t * dir + static_cast<float>(kOffsetMm) * n2;
  const Eigen::Vector3f u = n2.unitOrthogonal(), v = n2.cross(u);
  const int n = q.params.samples;
  // Stratified cosine-weighted directions: a Hammersley set, shifted per point (Cranley-Patterson).
  // The shift depends on the pixel, not the frame: multipath is a function of the geometry, so a
  // still scene keeps one estimate instead of fresh Monte Carlo noise every frame.
  const std::uint64_t hash =
      counter_hash(q.seed, 0, cell, static_cast<std::uint64_t>(Stream::multipath));
  const double s1 = uniform_open(hash), s2 = uniform_open(mix64(hash));
  std::vector<Eigen::Vector3f> dirs(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    unsigned bits = static_cast<unsigned>(i), rev = 0;
    for (int b = 0; b < 16; ++b, bits >>= 1) rev = (rev << 1) | (bits & 1u);
    const double xi1 = std::fmod((i + 0.5) / n + s1, 1.0);
    const double xi2 = std::fmod(rev / 65536.0 + s2, 1.0);
    const double r = std::sqrt(xi1), phi = 2.0 * std::numbers::pi * xi2;
    dirs[static_cast<std::size_t>(i)] =
        (u * static_cast<float>(r * std::cos(phi)) + v * static_cast<float>(r * std::sin(phi)) +
         n2 * static_cast<float>(std::sqrt(std::max(1.0 - xi1, 0.0))))
            .normalized();
  }
  std::vector<Hit> hits(static_cast<std::size_t>(n));
  rc.intersect(p2, dirs.data(), n, hits.data());
  // Which P1 the source lights: a shadow ray from the camera to each.
  std::vector<Eigen::Vector3f> to_p1;
  std::vector<double> weight, excess, d1s;
  for (int i = 0; i < n; ++i) {
    const Hit& h1 = hits[static_cast<std::size_t>(i)];
    if (!h1.hit()) continue;
    const Eigen::Vector3f& w = dirs[static_cast<std::size_t>(i)];
    const Eigen::Vector3f p1 = p2 + h1.t * w;
    const Eigen::Vector3f n1 = rc.facing_normal(h1, w);  // the side facing P2
    const Eigen::Vector3f to_camera = origin - p1;
    const double d1 = to_camera.norm();
    const double cos1 = n1.dot(to_camera) / d1;
    const double rho1 = diffuse_albedo(rc.material(h1), q.material_optics);
    if (cos1 <= 0 || rho1 <= 0) continue;
    const double gap = 0.5 * (d1 + (p1 - p2).norm() - d2);
    if (gap < q.params.min_gap_mm) continue;
    to_p1.push_back(-to_camera / static_cast<float>(d1));
    weight.push_back(rho1 * cos1 / (d1 * d1 * n));
    excess.push_back(gap);
    d1s.push_back(d1);
  }
  std::vector<Hit> shadow(to_p1.size());
  rc.intersect(origin, to_p1.data(), static_cast<int>(to_p1.size()), shadow.data());
  IndirectRatio out;
  for (std::size_t i = 0; i < to_p1.size(); ++i) {
    if (!shadow[i].hit() || std::abs(shadow[i].t - d1s[i]) > 0.5 + 1e-3 * d1s[i]) continue;
    out.light += weight[i];
    for (std::size_t f = 0; f < q.k_per_mm.size(); ++f) {
      out.phasor[f] += weight[i] * std::polar(1.0, q.k_per_mm[f] * excess[i]);
    }
  }
  return out;
}

}  // namespace

IndirectField IndirectField::estimate(const Request& q) {
  IndirectField f;
  const int step = std::max(q.params.grid_step_px, 1);
  const std::vector<int> xs = grid_positions(q.roi.min().x(), q.roi.max().x(), step);
  const std::vector<int> ys = grid_positions(q.roi.min().y(), q.roi.max().y(), step);
  f.nx_ = static_cast<int>(xs.size());
  f.ny_ = static_cast<int>(ys.size());
  f.frequencies_ = static_cast<int>(q.k_per_mm.size());
  f.step_ = step;
  f.nodes_.resize(xs.size() * ys.size());
  tbb::parallel_for(tbb::blocked_range<int>(0, f.ny_), [&](const tbb::blocked_range<int>& rows) {
    for (int j = rows.begin(); j < rows.end(); ++j) {
      for (int i = 0; i < f.nx_; ++i) {
        f.nodes_[static_cast<std::size_t>(j * f.nx_ + i)] =
            centre_node(q, xs[static_cast<std::size_t>(i)], ys[static_cast<std::size_t>(j)]);
      }
    }
  });
  f.xs_ = xs;
  f.ys_ = ys;
  f.request_ = q;
  return f;
}

IndirectField::Node IndirectField::centre_node(const Request& q, int x, int y) {
  const Eigen::Vector3f dir = q.camera_to_world.linear().cast<float>() *
                              pixel_ray(*q.camera, x, y).normalized().cast<float>();
  const Eigen::Vector3f origin = q.camera_to_world.translation().cast<float>();
  Hit h;
  q.raycaster->intersect(origin, &dir, 1, &h);
  Node node;
  if (!h.hit()) return node;
  node.object = h.object;
  node.normal = q.raycaster->facing_normal(h, dir);
  const auto cell = static_cast<std::uint64_t>(y) * 65536u + static_cast<std::uint64_t>(x);
  node.ratio = point_ratio(q, origin, dir, h, cell);
  return node;
}

IndirectRatio IndirectField::at(int x, int y, int object, const Eigen::Vector3f& normal) const {
  IndirectRatio out;
  if (nodes_.empty()) return out;
  const auto [i, fx] = locate(xs_, step_, x);
  const auto [j, fy] = locate(ys_, step_, y);
  double total = 0;
  for (int dj = 0; dj <= 1; ++dj) {
    for (int di = 0; di <= 1; ++di) {
      const int ii = std::min(i + di, nx_ - 1), jj = std::min(j + dj, ny_ - 1);
      const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
      const Node& n = node(ii, jj);
      if (n.object != object || w <= 0 || n.normal.dot(normal) < kSameFacing) continue;
      total += w;
      out.light += w * n.ratio.light;
      for (int k = 0; k < frequencies_; ++k)
        out.phasor[static_cast<std::size_t>(k)] += w * n.ratio.phasor[static_cast<std::size_t>(k)];
    }
  }
  if (total <= 0) {
    const Node own = centre_node(request_, x, y);
    return own.object == object ? own.ratio : IndirectRatio{};
  }
  out.light /= total;
  for (auto& p : out.phasor) p /= total;
  return out;
}

IndirectRatio IndirectField::ratio(IndirectRatio g, double indirect_gain, double amplitude) {
  if (!(amplitude > 0) || !(indirect_gain > 0)) return {};
  const double scale = indirect_gain / amplitude;
  g.light *= scale;
  for (auto& p : g.phasor) p *= scale;
  return g;
}

}  // namespace tofnav::sim
