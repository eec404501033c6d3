#pragma once
// Stage "accept / reject": the tests a refined, verified pose must pass to be taken, in order;
// the first one it fails is its Rejection.

#include "pose/icp.hpp"
#include "pose/model.hpp"
#include "pose/rejection.hpp"
#include "pose/tracker_params.hpp"
#include "pose/verify.hpp"

namespace tofnav::pose {

/// Where a pose comes from: tracked from a prediction, or detected from scratch (judged
/// more strictly on noisy frames).
enum class PoseOrigin { tracked, detected };

/// The acceptance figures in effect on a frame, for detected and for tracked poses: on a
/// noisy frame TrackerParams::noisy's (stricter score and normal spread; a tracked pose's
/// anchor relaxed, since the smoothing flattens the inside of a cup a few pixels wide).
struct AcceptanceFigures {
  AcceptParams detected;
  AcceptParams tracked;
};
AcceptanceFigures acceptance_figures(const TrackerParams& params, bool noisy);

class PoseJudge {
 public:
  /// `params` for the ICP inliers, the working volume and the confirmation's figures.
  PoseJudge(const Model& model, const TrackerParams& params, const AcceptanceFigures& figures)
      : model_(model), params_(params), figures_(figures) {}
  /// The first test the pose fails; Rejection::none when it passes them all.
  Rejection operator()(const IcpResult& icp, const Verification& v, PoseOrigin origin) const;
  bool accept(const IcpResult& icp, const Verification& v, PoseOrigin origin) const {
    return (*this)(icp, v, origin) == Rejection::none;
  }
  /// Every test but the score's and the anchor's.
  Rejection shape(const IcpResult& icp, const Verification& v) const;
  /// The anchor (the model's reference region, the cup) seen and agreeing, or hidden
  /// behind an occluder.
  bool anchor_ok(const Verification& v, PoseOrigin origin) const;
  /// A candidate for the confirmation over frames: the shape's tests, and the score and the
  /// anchor at the confirmation's figures (ConfirmParams).
  bool tentative(const IcpResult& icp, const Verification& v) const;

 private:
  const AcceptParams& figures(PoseOrigin origin) const {
    return origin == PoseOrigin::tracked ? figures_.tracked : figures_.detected;
  }
  const Model& model_;
  const TrackerParams& params_;
  AcceptanceFigures figures_;
};

}  // namespace tofnav::pose
