// Hypothesize-and-test detection in an unorganised cloud (Papazov and Burschka 2010) with
// kd-tree verification and point-to-plane ICP; see unorganized.hpp.
#include "pose/unorganized.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Cholesky>

namespace tofnav::pose {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3f;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The frame of an oriented pair: origin at the midpoint, x along p1 -> p2, y the first
/// normal made orthogonal to x. False when the normal is (nearly) parallel to the pair.
bool pair_frame(const Vector3f& p1, const Vector3f& n1, const Vector3f& p2, Isometry3d& frame) {
  const Eigen::Vector3d x = (p2 - p1).cast<double>().normalized();
  Eigen::Vector3d y = n1.cast<double>() - n1.cast<double>().dot(x) * x;
  if (y.norm() < 0.1) return false;
  y.normalize();
  frame.setIdentity();
  frame.linear().col(0) = x;
  frame.linear().col(1) = y;
  frame.linear().col(2) = x.cross(y);
  frame.translation() = 0.5 * (p1 + p2).cast<double>();
  return true;
}

struct Hypothesis {
  Isometry3d pose;
  int supported = 0;
  double share = 0;
};

/// Nearest-neighbour support of the facing model points in `indices` (Papazov's
/// verification without the camera): a point counts when a sampled scene point lies within
/// `tolerance` and its normal agrees. `limit` facing points at most; stops early once
/// `needed` supported points cannot be reached (then returns false).
struct Support {
  int facing = 0, supported = 0;
};
bool support(const Model& model, const std::vector<std::uint32_t>& indices, const Isometry3d& pose,
             const Scene& scene, float tolerance, float min_cos, int limit, int needed,
             Support& out) {
  out = {};
  const Eigen::Matrix3f r = pose.linear().cast<float>();
  const Vector3f t = pose.translation().cast<float>();
  const float tol_sq = tolerance * tolerance;
  for (std::uint32_t i : indices) {
    const Vector3f n = r * model.normals[i];
    const Vector3f p = r * model.points[i] + t;
    if (n.dot(scene.viewpoint - p) <= 0) continue;
    ++out.facing;
    std::uint32_t j;
    float d_sq;
    if (scene.sampled.nearest(p, j, d_sq) && d_sq <= tol_sq && scene.normals[j].dot(n) >= min_cos) {
      ++out.supported;
    }
    if (out.facing >= limit) break;
    if (needed > 0 && out.supported + (limit - out.facing) < needed) return false;
  }
  return needed <= 0 || out.supported >= needed;
}

double rotation_gap_deg(const Model& model, const Isometry3d& a, const Isometry3d& b) {
  if (model.symmetric) {
    const Eigen::Vector3d za = a.linear() * model.symmetry_axis;
    const Eigen::Vector3d zb = b.linear() * model.symmetry_axis;
    return std::atan2(za.cross(zb).norm(), za.dot(zb)) * 180 / std::numbers::pi;
  }
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / std::numbers::pi;
}

}  // namespace

Fit measure_fit(const Model& model, const Isometry3d& model_to_scene, const PointIndex& scene,
                double inlier_mm) {
  Fit fit;
  fit.points = static_cast<int>(model.points.size());
  const Eigen::Matrix3f r = model_to_scene.linear().cast<float>();
  const Vector3f t = model_to_scene.translation().cast<float>();
  const float gate = float(inlier_mm * inlier_mm);
  double sq = 0;
  for (const Vector3f& q : model.points) {
    std::uint32_t j;
    float d_sq;
    if (scene.nearest(r * q + t, j, d_sq) && d_sq <= gate) {
      ++fit.inliers;
      sq += d_sq;
    }
  }
  fit.inlier_share = fit.points > 0 ? double(fit.inliers) / fit.points : 0;
  fit.rms_mm = fit.inliers > 0 ? std::sqrt(sq / fit.inliers) : 0;
  return fit;
}

CloudIcpResult refine_icp_cloud(const Model& model, const Isometry3d& initial,
                                const PointIndex& scene, const Vector3f& viewpoint,
                                const CloudIcpParams& params,
                                const std::vector<std::uint32_t>& subset) {
  CloudIcpResult result;
  result.model_to_scene = initial;
  double gate = params.initial_gate_mm;
  const double lever = std::max(1.0, 0.5 * model.diameter);
  const std::size_t count = subset.empty() ? model.points.size() : subset.size();
  for (int iteration = 0; iteration < params.max_iterations; ++iteration) {
    const Eigen::Matrix3f r = result.model_to_scene.linear().cast<float>();
    const Vector3f t = result.model_to_scene.translation().cast<float>();
    const Eigen::Vector3d c = result.model_to_scene * model.centre;
    Matrix6d h = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    double sq = 0;
    int inliers = 0;
    const float gate_sq = float(gate * gate);
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t i = subset.empty() ? std::uint32_t(k) : subset[k];
      const Vector3f p = r * model.points[i] + t;
      const Vector3f n = r * model.normals[i];
      if (n.dot(viewpoint - p) <= 0) continue;  // faces away from the sensor
      std::uint32_t j;
      float d_sq;
      if (!scene.nearest(p, j, d_sq) || d_sq > gate_sq) continue;
      const Eigen::Vector3d nd = n.cast<double>();
      const double res = nd.dot((p - scene.points()[j]).cast<double>());
      const double u = res / gate;
      if (std::abs(u) >= 1) continue;
      const double w = (1 - u * u) * (1 - u * u);  // Tukey biweight
      Vector6d jac;
      jac.head<3>() = (p.cast<double>() - c).cross(nd);
      jac.tail<3>() = nd;
      h += w * jac * jac.transpose();
      g += w * jac * res;
      sq += res * res;
      ++inliers;
    }
    result.iterations = iteration + 1;
    result.inliers = inliers;
    if (inliers < params.min_inliers) break;
    result.rms_mm = std::sqrt(sq / inliers);
    h.diagonal().array() += 1e-9 * h.trace();
    const Vector6d step = -h.ldlt().solve(g);
    if (!step.allFinite()) break;
    // x -> R(w) (x - c) + c + v, applied after the current pose.
    const Eigen::Vector3d w = step.head<3>();
    Isometry3d delta = Isometry3d::Identity();
    if (w.norm() > 0) delta.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    delta.translation() = c + step.tail<3>() - delta.linear() * c;
    result.model_to_scene = delta * result.model_to_scene;
    gate = std::max(params.min_gate_mm, std::min(gate, 3.0 * result.rms_mm));
    if (step.tail<3>().norm() + w.norm() * lever < params.converged_mm) {
      result.converged = true;
      break;
    }
  }
  return result;
}

UnorganizedDetection detect_unorganized(const Model& model, const Scene& scene,
                                        const UnorganizedParams& params) {
  UnorganizedDetection out;
  if (scene.points.size() < 2 || model.verify_points.empty()) return out;
  std::mt19937_64 rng(params.seed);
  std::vector<std::uint32_t> order = model.verify_points;
  std::shuffle(order.begin(), order.end(), rng);
  const float tolerance = float(params.support_tolerance * model.sample_step_mm);
  const float min_cos = float(params.min_normal_cos);
  const int needed = static_cast<int>(std::ceil(params.quick_min_share * params.quick_points));
  const float min_sq = float(model.pair_min_mm * model.pair_min_mm);
  std::uniform_int_distribution<std::size_t> pick_first(0, scene.points.size() - 1);

  std::vector<Hypothesis> kept;
  std::vector<std::pair<std::uint32_t, float>> near;
  std::vector<std::uint32_t> partners;
  for (int f = 0; f < params.first_points; ++f) {
    const std::size_t a = pick_first(rng);
    const Vector3f& p1 = scene.points[a];
    const Vector3f& n1 = scene.normals[a];
    scene.sampled.within(p1, float(model.pair_max_mm), near);
    partners.clear();
    for (const auto& [j, d_sq] : near)
      if (d_sq >= min_sq) partners.push_back(j);
    if (partners.empty()) continue;
    for (int s = 0; s < params.second_points; ++s) {
      const std::uint32_t b =
          partners[std::uniform_int_distribution<std::size_t>(0, partners.size() - 1)(rng)];
      const Vector3f& p2 = scene.points[b];
      std::uint32_t key;
      if (!pair_key(p1, n1, p2, scene.normals[b], model, key)) continue;
      const auto bucket = model.pairs.find(key);
      if (bucket == model.pairs.end()) continue;
      Isometry3d scene_frame;
      if (!pair_frame(p1, n1, p2, scene_frame)) continue;
      const auto& pairs = bucket->second;
      const int tries = std::min<int>(params.max_pairs_per_bucket, int(pairs.size()));
      for (int k = 0; k < tries; ++k) {
        const ModelPair& mp =
            int(pairs.size()) <= params.max_pairs_per_bucket
                ? pairs[k]
                : pairs[std::uniform_int_distribution<std::size_t>(0, pairs.size() - 1)(rng)];
        Isometry3d model_frame;
        if (!pair_frame(model.points[mp.i], model.normals[mp.i], model.points[mp.j],
                        model_frame)) {
          continue;
        }
        const Isometry3d pose = scene_frame * model_frame.inverse();
        ++out.hypotheses;
        Support quick;
        if (!support(model, order, pose, scene, tolerance, min_cos, params.quick_points, needed,
                     quick)) {
          continue;
        }
        ++out.verified;
        Support full;
        support(model, model.verify_points, pose, scene, tolerance, min_cos,
                int(model.verify_points.size()), 0, full);
        kept.push_back({pose, full.supported,
                        full.facing > 0 ? double(full.supported) / full.facing : 0.0});
      }
    }
  }
  if (kept.empty()) return out;

  // The best distinct hypotheses, refined on the verification points, then ranked by fit.
  std::sort(kept.begin(), kept.end(),
            [](const Hypothesis& x, const Hypothesis& y) { return x.supported > y.supported; });
  std::vector<Hypothesis> distinct;
  for (const Hypothesis& h : kept) {
    bool same = false;
    for (const Hypothesis& d : distinct) {
      same = same || ((h.pose * model.centre - d.pose * model.centre).norm() < params.distinct_mm &&
                      rotation_gap_deg(model, h.pose, d.pose) < params.distinct_deg);
    }
    if (!same) distinct.push_back(h);
    if (int(distinct.size()) >= params.candidates) break;
  }
  out.candidates = static_cast<int>(distinct.size());
  CloudIcpParams coarse = params.icp;
  coarse.max_iterations = std::min(coarse.max_iterations, 15);
  int best = -1;
  Fit best_fit;
  Isometry3d best_pose = Isometry3d::Identity();
  for (std::size_t c = 0; c < distinct.size(); ++c) {
    const CloudIcpResult r = refine_icp_cloud(model, distinct[c].pose, scene.full, scene.viewpoint,
                                              coarse, model.verify_points);
    const Fit fit = measure_fit(model, r.model_to_scene, scene.full, params.inlier_mm);
    if (best < 0 || fit.inliers > best_fit.inliers) {
      best = static_cast<int>(c);
      best_fit = fit;
      best_pose = r.model_to_scene;
    }
  }
  out.coarse_support = distinct[best].share;
  out.icp = refine_icp_cloud(model, best_pose, scene.full, scene.viewpoint, params.icp);
  out.model_to_scene = out.icp.model_to_scene;
  out.fit = measure_fit(model, out.model_to_scene, scene.full, params.inlier_mm);
  if (out.fit.inliers < best_fit.inliers) {  // the final ICP made it worse: keep the coarse one
    out.model_to_scene = best_pose;
    out.fit = best_fit;
  }
  out.found = out.fit.inliers > 0;
  return out;
}

}  // namespace tofnav::pose
