#include "pose/acceptance.hpp"

namespace tofnav::pose {

AcceptanceFigures acceptance_figures(const TrackerParams& params, bool noisy) {
  AcceptanceFigures f{params.accept, params.accept};
  if (!noisy) return f;
  for (AcceptParams* a : {&f.detected, &f.tracked}) {
    a->min_score = params.noisy.min_score;
    a->min_normal_spread = params.noisy.min_normal_spread;
  }
  f.tracked.anchor.min_score = params.noisy.tracked_anchor_min_score;
  f.tracked.anchor.min_support = params.noisy.tracked_anchor_min_support;
  return f;
}

Rejection PoseJudge::shape(const IcpResult& icp, const Verification& v) const {
  const AcceptParams& a = figures_.detected;  // the shape's tests are the same for both
  if (v.in_view < a.min_facing_share * static_cast<double>(model_.verify_points.size()))
    return Rejection::in_view;
  if (icp.inliers < params_.icp.min_inliers) return Rejection::inliers;
  if (v.support_share < a.min_support_share) return Rejection::support;
  if (v.violation_share > a.max_violation_share) return Rejection::violation;
  // Measured (>= 0) only when the test is on.
  if (v.raw_violation_share > a.max_raw_violation_share) return Rejection::raw_violation;
  if (v.contour_share < a.min_contour_share) return Rejection::contour;
  if (v.contour < a.min_contour_points * v.facing) return Rejection::contour_points;
  if (v.normal_spread < a.min_normal_spread) return Rejection::normal_spread;
  if ((icp.model_to_camera * model_.centre).z() > params_.max_depth_mm) return Rejection::depth;
  if (icp.rms_mm > a.max_rms_mm) return Rejection::rms;
  if (v.misaligned_share > a.max_misaligned_share) return Rejection::misaligned;
  return Rejection::none;
}

Rejection PoseJudge::operator()(const IcpResult& icp, const Verification& v,
                                PoseOrigin origin) const {
  if (const Rejection r = shape(icp, v); r != Rejection::none) return r;
  if (v.score < figures(origin).min_score) return Rejection::score;
  if (!anchor_ok(v, origin)) return Rejection::anchor;
  return Rejection::none;
}

bool PoseJudge::anchor_ok(const Verification& v, PoseOrigin origin) const {
  const AnchorParams& a = figures(origin).anchor;
  const double n = model_.anchor_verify_points;
  if (n == 0) return true;
  if (v.anchor_in_view < a.min_facing * n) return false;  // out of view
  const bool hidden = v.anchor_occluded >= a.min_occluded * v.anchor_facing;
  if (!hidden) return v.anchor_score >= a.min_score && v.anchor_supported >= a.min_support * n;
  // Hidden behind an occluder: most of it occluded, (almost) nothing seen through it.
  // The rest of the model must then agree all the better (a pose pushed behind the scene
  // hides its anchor too, but sees through elsewhere).
  return v.anchor_occluded_near <= a.hidden_max_near * v.anchor_occluded &&
         v.anchor_violated + v.anchor_misaligned <= 0.05 * v.anchor_facing &&
         v.violation_share <= a.hidden_max_violation && v.score >= a.hidden_min_score &&
         v.contour_share >= a.hidden_min_contour;
}

bool PoseJudge::tentative(const IcpResult& icp, const Verification& v) const {
  const ConfirmParams& c = params_.noisy.confirm;
  const double n = model_.anchor_verify_points;
  const bool anchor =
      anchor_ok(v, PoseOrigin::detected) ||
      (v.anchor_in_view >= figures_.detected.anchor.min_facing * n &&
       v.anchor_score >= c.min_anchor_score && v.anchor_supported >= c.min_anchor_support * n);
  return shape(icp, v) == Rejection::none && v.score >= c.min_score && anchor;
}

}  // namespace tofnav::pose
