#pragma once
// Stage "accept / reject": the tests a refined, verified pose must pass to be taken, in order;
// the first one it fails is its Rejection.

#include "pose/icp.hpp"
#include "pose/model.hpp"
#include "pose/rejection.hpp"
#include "pose/verify.hpp"

namespace tofnav::pose {

struct TrackerParams;

/// Where a pose comes from: tracked from a prediction, or detected from scratch (judged
/// more strictly on noisy frames).
enum class PoseOrigin { tracked, detected };

class PoseJudge {
 public:
  /// `noisy`: the frame was smoothed (TrackerParams' noisy-sensor figures apply).
  PoseJudge(const Model& model, const TrackerParams& params, bool noisy)
      : model_(model), params_(params), noisy_(noisy) {}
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
  /// anchor at the confirmation's figures (TrackerParams::confirm_frames).
  bool tentative(const IcpResult& icp, const Verification& v) const;

 private:
  const Model& model_;
  const TrackerParams& params_;
  bool noisy_;
};

}  // namespace tofnav::pose
