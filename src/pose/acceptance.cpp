#include "pose/acceptance.hpp"

#include "pose/tracker_params.hpp"

namespace tofnav::pose {

Rejection PoseJudge::shape(const IcpResult& icp, const Verification& v) const {
  const TrackerParams& p = params_;
  if (v.in_view < p.min_facing_share * static_cast<double>(model_.verify_points.size()))
    return Rejection::in_view;
  if (icp.inliers < p.icp.min_inliers) return Rejection::inliers;
  if (v.support_share < p.min_support_share) return Rejection::support;
  if (v.violation_share > p.max_violation_share) return Rejection::violation;
  // Measured (>= 0) only when the test is on.
  if (v.raw_violation_share > p.max_raw_violation_share) return Rejection::raw_violation;
  if (v.contour_share < p.min_contour_share) return Rejection::contour;
  if (v.contour < p.min_contour_points * v.facing) return Rejection::contour_points;
  if (v.normal_spread < (noisy_ ? p.min_normal_spread_smoothed : p.min_normal_spread))
    return Rejection::normal_spread;
  if ((icp.model_to_camera * model_.centre).z() > p.max_depth_mm) return Rejection::depth;
  if (icp.rms_mm > p.max_rms_mm) return Rejection::rms;
  if (v.misaligned_share > p.max_misaligned_share) return Rejection::misaligned;
  return Rejection::none;
}

Rejection PoseJudge::operator()(const IcpResult& icp, const Verification& v,
                                PoseOrigin origin) const {
  if (const Rejection r = shape(icp, v); r != Rejection::none) return r;
  if (v.score < (noisy_ ? params_.min_score_smoothed : params_.min_score)) return Rejection::score;
  if (!anchor_ok(v, origin)) return Rejection::anchor;
  return Rejection::none;
}

bool PoseJudge::anchor_ok(const Verification& v, PoseOrigin origin) const {
  const TrackerParams& p = params_;
  const double n = model_.anchor_verify_points;
  if (n == 0) return true;
  if (v.anchor_in_view < p.min_anchor_facing * n) return false;  // out of view
  const bool hidden = v.anchor_occluded >= p.min_anchor_occluded * v.anchor_facing;
  if (!hidden) {
    const bool relaxed = noisy_ && origin == PoseOrigin::tracked;
    return v.anchor_score >= (relaxed ? p.min_anchor_score_smoothed : p.min_anchor_score) &&
           v.anchor_supported >=
               (relaxed ? p.min_anchor_support_smoothed : p.min_anchor_support) * n;
  }
  // Hidden behind an occluder: most of it occluded, (almost) nothing seen through it.
  // The rest of the model must then agree all the better (a pose pushed behind the scene
  // hides its anchor too, but sees through elsewhere).
  return v.anchor_occluded_near <= p.hidden_anchor_max_near * v.anchor_occluded &&
         v.anchor_violated + v.anchor_misaligned <= 0.05 * v.anchor_facing &&
         v.violation_share <= p.hidden_anchor_max_violation &&
         v.score >= p.hidden_anchor_min_score && v.contour_share >= p.hidden_anchor_min_contour;
}

bool PoseJudge::tentative(const IcpResult& icp, const Verification& v) const {
  const TrackerParams& p = params_;
  const double n = model_.anchor_verify_points;
  const bool anchor = anchor_ok(v, PoseOrigin::detected) ||
                      (v.anchor_in_view >= p.min_anchor_facing * n &&
                       v.anchor_score >= p.confirm_min_anchor_score &&
                       v.anchor_supported >= p.confirm_min_anchor_support * n);
  return shape(icp, v) == Rejection::none && v.score >= p.confirm_min_score && anchor;
}

}  // namespace tofnav::pose
