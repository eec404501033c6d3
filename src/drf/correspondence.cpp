#include "drf/correspondence.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "drf/chi_square.hpp"
#include "geometry/rotation.hpp"

namespace tofnav::drf {
namespace {

struct Hypothesis {
  std::vector<int> assignment;
  int count = 0;
  MarkerPoseFit fit;
};

class Search {
 public:
  Search(const MarkerGeometry& tool, std::span<const MeasuredMarker> measured,
         const std::vector<bool>& available, const MatchParams& params)
      : tool_(tool), measured_(measured), available_(available), params_(params) {
    const int n = static_cast<int>(measured.size());
    dist_.assign(static_cast<std::size_t>(n * n), 0.0);
    tol_.assign(static_cast<std::size_t>(n * n), 0.0);
    const double model_var = 2.0 * params.model_sigma * params.model_sigma;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const Eigen::Vector3d d = measured[j].position - measured[i].position;
        const double len = d.norm();
        const Eigen::Vector3d u = len > 1e-9 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitX();
        const double var = u.dot((measured[i].covariance + measured[j].covariance) * u) + model_var;
        dist_[idx(i, j)] = len;
        tol_[idx(i, j)] = std::clamp(params.distance_sigma_gate * std::sqrt(std::max(var, 0.0)),
                                     params.min_distance_tolerance, params.max_distance_tolerance);
      }
    assignment_.assign(tool.markers.size(), -1);
    used_.assign(static_cast<std::size_t>(n), false);
  }

  /// All complete assignments with >= min_markers markers; false when the cap was hit.
  bool run(std::vector<std::vector<int>>& leaves) {
    leaves_ = &leaves;
    descend(0, 0);
    return leaves.size() <= static_cast<std::size_t>(params_.max_hypotheses);
  }

 private:
  std::size_t idx(int i, int j) const {
    return static_cast<std::size_t>(i * static_cast<int>(measured_.size()) + j);
  }

  void descend(int model_index, int count) {
    if (leaves_->size() > static_cast<std::size_t>(params_.max_hypotheses)) return;
    const int m = static_cast<int>(tool_.markers.size());
    if (model_index == m) {
      if (count >= params_.min_markers) leaves_->push_back(assignment_);
      return;
    }
    const int n = static_cast<int>(measured_.size());
    for (int j = 0; j < n; ++j) {
      if (used_[static_cast<std::size_t>(j)] || !available_[static_cast<std::size_t>(j)]) continue;
      bool consistent = true;
      for (int a = 0; a < model_index && consistent; ++a) {
        const int i = assignment_[static_cast<std::size_t>(a)];
        if (i < 0) continue;
        consistent = std::abs(dist_[idx(i, j)] - tool_.distance(a, model_index)) <= tol_[idx(i, j)];
      }
      if (!consistent) continue;
      assignment_[static_cast<std::size_t>(model_index)] = j;
      used_[static_cast<std::size_t>(j)] = true;
      descend(model_index + 1, count + 1);
      used_[static_cast<std::size_t>(j)] = false;
      assignment_[static_cast<std::size_t>(model_index)] = -1;
    }
    // "Not seen" branch, only while enough model markers remain to reach the minimum.
    if (count + (m - model_index - 1) >= params_.min_markers) descend(model_index + 1, count);
  }

  const MarkerGeometry& tool_;
  std::span<const MeasuredMarker> measured_;
  const std::vector<bool>& available_;
  const MatchParams& params_;
  std::vector<double> dist_, tol_;
  std::vector<int> assignment_;
  std::vector<bool> used_;
  std::vector<std::vector<int>>* leaves_ = nullptr;
};

bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const MatchParams& p) {
  return (a.translation() - b.translation()).norm() <= p.same_pose_translation &&
         geometry::rotation_angle(a.linear(), b.linear()) <=
             p.same_pose_rotation_deg * std::numbers::pi / 180.0;
}

}  // namespace

double prior_distance(const ToolPrior& prior, const MarkerPoseFit& fit) {
  Vector6d d;
  d.head<3>() = fit.tool_to_camera.translation() - prior.tool_to_camera.translation();
  d.tail<3>() =
      geometry::so3_log(fit.tool_to_camera.linear() * prior.tool_to_camera.linear().transpose());
  const Matrix6d c = prior.covariance + fit.covariance;
  return d.dot(c.ldlt().solve(d));
}

ToolMatch match_tool(const MarkerGeometry& tool, std::span<const MeasuredMarker> measured,
                     const std::vector<bool>& available, const MatchParams& params,
                     const ToolPrior* prior, bool allow_three) {
  ToolMatch out;
  out.name = tool.name;
  out.measured_index.assign(tool.markers.size(), -1);
  std::vector<std::vector<int>> leaves;
  Search search(tool, measured, available, params);
  if (!search.run(leaves)) {
    out.reason =
        "too many consistent assignments (> " + std::to_string(params.max_hypotheses) + ")";
    return out;
  }
  std::vector<Hypothesis> plausible;
  const double prior_gate = chi_square_quantile(params.prior_gate_probability, 6.0);
  bool three_refused = false;
  for (const auto& leaf : leaves) {
    std::vector<Eigen::Vector3d> model;
    std::vector<MeasuredMarker> meas;
    for (std::size_t a = 0; a < leaf.size(); ++a) {
      if (leaf[a] < 0) continue;
      model.push_back(tool.markers[a]);
      meas.push_back(measured[static_cast<std::size_t>(leaf[a])]);
    }
    Hypothesis h;
    h.assignment = leaf;
    h.count = static_cast<int>(model.size());
    h.fit = fit_marker_pose(model, meas, params.model_sigma);
    if (!h.fit.ok) continue;
    const double limit = chi_square_quantile(params.fre_gate_probability, h.fit.dof);
    if (h.fit.chi2 > limit || h.fit.fre > params.max_fre) continue;
    if (h.count == 3 && !allow_three && !(prior && prior_distance(*prior, h.fit) <= prior_gate)) {
      three_refused = true;
      continue;
    }
    plausible.push_back(std::move(h));
  }
  out.hypotheses = static_cast<int>(plausible.size());
  if (plausible.empty()) {
    out.reason = leaves.empty() ? "fewer than " + std::to_string(params.min_markers) +
                                      " markers with consistent distances"
                 : three_refused
                     ? "three markers only, with clutter in view and no prior to confirm them"
                     : "no assignment with plausible residuals (FRE / chi-square)";
    return out;
  }
  int best_count = 0;
  for (const auto& h : plausible) best_count = std::max(best_count, h.count);
  const Hypothesis* best = nullptr;
  for (const auto& h : plausible) {
    if (h.count != best_count) continue;
    if (!best || h.fit.chi2 < best->fit.chi2) best = &h;
  }
  for (const auto& h : plausible) {
    if (h.count == best_count &&
        !same_pose(h.fit.tool_to_camera, best->fit.tool_to_camera, params)) {
      out.reason = "ambiguous: two assignments of " + std::to_string(best_count) +
                   " markers fit with different poses";
      out.hypotheses = static_cast<int>(plausible.size());
      return out;
    }
  }
  out.found = true;
  out.prior_used = best->count == 3 && !allow_three;
  out.measured_index = best->assignment;
  out.markers_used = best->count;
  out.fit = best->fit;
  out.chi2_threshold = chi_square_quantile(params.fre_gate_probability, best->fit.dof);
  return out;
}

MatchResult match_tools(std::span<const MarkerGeometry> tools,
                        std::span<const MeasuredMarker> measured, const MatchParams& params,
                        std::span<const std::optional<ToolPrior>> priors,
                        std::span<const std::vector<MeasuredMarker>> per_tool) {
  if (!priors.empty() && priors.size() != tools.size()) {
    throw std::invalid_argument("match_tools: priors must be empty or one per tool");
  }
  if (!per_tool.empty() && per_tool.size() != tools.size()) {
    throw std::invalid_argument("match_tools: per_tool must be empty or one per tool");
  }
  for (const auto& v : per_tool)
    if (!v.empty() && v.size() != measured.size())
      throw std::invalid_argument("match_tools: a per_tool set differs in size from measured");
  MatchResult result;
  result.tools.resize(tools.size());
  result.owner.assign(measured.size(), -1);
  std::vector<bool> available(measured.size(), true);
  std::vector<bool> resolved(tools.size(), false);
  for (std::size_t k = 0; k < tools.size(); ++k) result.tools[k].name = tools[k].name;
  // Greedy: the best match among the unresolved tools claims its centres; the rest re-match
  // against what is left.
  for (std::size_t round = 0; round < tools.size(); ++round) {
    int best = -1;
    ToolMatch best_match;
    const auto free_count = std::count(available.begin(), available.end(), true);
    const bool allow_three = free_count <= params.max_unexplained_for_three;
    for (std::size_t k = 0; k < tools.size(); ++k) {
      if (resolved[k]) continue;
      const ToolPrior* prior = priors.empty() || !priors[k] ? nullptr : &*priors[k];
      const bool placed = !per_tool.empty() && !per_tool[k].empty();
      ToolMatch m =
          match_tool(tools[k], placed ? std::span<const MeasuredMarker>(per_tool[k]) : measured,
                     available, params, prior, allow_three);
      if (placed) {
        // The centres' own depths too; the match with more markers wins (a lagging prediction
        // scales the placed distances and can cost a marker), the placed one on a tie.
        ToolMatch own = match_tool(tools[k], measured, available, params, prior, allow_three);
        if (own.found && (!m.found || own.markers_used > m.markers_used)) m = std::move(own);
      }
      if (!m.found) {
        result.tools[k] = std::move(m);
        continue;
      }
      const bool better = best < 0 || m.markers_used > best_match.markers_used ||
                          (m.markers_used == best_match.markers_used &&
                           m.fit.chi2 / std::max(1, m.fit.dof) <
                               best_match.fit.chi2 / std::max(1, best_match.fit.dof));
      if (better) {
        best = static_cast<int>(k);
        best_match = std::move(m);
      }
    }
    if (best < 0) break;
    for (int j : best_match.measured_index)
      if (j >= 0) {
        available[static_cast<std::size_t>(j)] = false;
        result.owner[static_cast<std::size_t>(j)] = best;
      }
    resolved[static_cast<std::size_t>(best)] = true;
    result.tools[static_cast<std::size_t>(best)] = std::move(best_match);
  }
  return result;
}

}  // namespace tofnav::drf
