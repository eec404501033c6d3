#pragma once
// The explicit per-frame value of the tracker: the prepared frame, the parameters in effect
// for it (the tolerances and ICP gates at its noise), and what every stage does with them:
// refine a pose by ICP, verify it, judge it.

#include <memory>
#include <optional>
#include <utility>

#include <Eigen/Geometry>

#include "camera/pinhole.hpp"
#include "core/track_status.hpp"
#include "pose/acceptance.hpp"
#include "pose/detection_scene.hpp"
#include "pose/icp.hpp"
#include "pose/model.hpp"
#include "pose/prepared_frame.hpp"
#include "pose/tracker_params.hpp"
#include "pose/verify.hpp"

namespace tofnav::pose {

/// The parameters in effect for one frame, computed once: TrackerParams with the ICP gates
/// and the verification tolerance widened to the frame's noise and, on a noisy frame,
/// TrackerParams::noisy's figures in place.
struct FrameParams {
  TrackerParams params;          ///< icp, verify at the noise of cloud(); accept for detections
  AcceptanceFigures accept;      ///< for detected and for tracked poses
  IcpParams fit_icp;             ///< ICP on a noisy frame's fit_cloud(), at the noise as measured
  double base_tolerance_mm = 0;  ///< TrackerParams::verify.tolerance_mm as given
};

FrameParams frame_params(const TrackerParams& params, const PreparedFrame& frame);

/// A refined pose with its verification.
struct PoseCandidate {
  IcpResult icp;
  Verification verification;
  bool slid = false;  ///< moved along its axis by the slide search
};

/// A pose the frame reports, with its status and, when not tracking, why.
struct Reported {
  PoseCandidate pose;
  TrackStatus status = TrackStatus::unverified;
  Rejection rejection = Rejection::none;
};

struct RefineOptions {
  Eigen::Vector3d locked = Eigen::Vector3d::Zero();  ///< IcpParams::locked_direction
  bool quick = false;      ///< a few iterations on the verification points (candidates)
  bool free_space = true;  ///< with the noisy frames' free-space pairs
};

class TrackFrame {
 public:
  TrackFrame(const Model& model, const camera::PinholeCamera& camera, const PreparedFrame& prepared,
             const FrameParams& params)
      : model_(model),
        camera_(camera),
        prepared_(prepared),
        params_(params),
        judge_(model, params.params, params.accept) {}

  const Model& model() const { return model_; }
  const camera::PinholeCamera& camera() const { return camera_; }
  const PreparedFrame& prepared() const { return prepared_; }
  const TrackerParams& params() const { return params_.params; }
  const PoseJudge& judge() const { return judge_; }
  bool noisy() const { return prepared_.smoothed; }
  /// The depth detection and verification read.
  const camera::OrganizedCloud& cloud() const { return prepared_.cloud(); }
  const camera::OrganizedCloud& fit_cloud() const;
  const camera::OrganizedCloud* fit_unmoved() const;

  /// ICP from `from` on `fit` (the fitted cloud of a noisy frame, else the frame's cloud()).
  IcpResult refine(const camera::OrganizedCloud& fit, const Eigen::Isometry3d& from,
                   const RefineOptions& options = {}) const;
  IcpResult refine(const Eigen::Isometry3d& from, const RefineOptions& options = {}) const {
    return refine(fit_cloud(), from, options);
  }
  /// The verification parameters and tolerance scale for a pose with ICP RMS `rms_mm`.
  std::pair<VerifyParams, double> verify_setup(const Eigen::Isometry3d& model_to_camera,
                                               double rms_mm) const;
  Verification verify(const IcpResult& icp) const;
  PoseCandidate verified(const IcpResult& icp) const { return {icp, verify(icp), false}; }
  Rejection judge(const PoseCandidate& c, PoseOrigin origin) const {
    return judge_(c.icp, c.verification, origin);
  }
  bool accept(const PoseCandidate& c, PoseOrigin origin) const {
    return judge(c, origin) == Rejection::none;
  }
  /// The frame's detection data (edge map, scene normals of cloud()), made on first use and
  /// shared by every detection on the frame.
  DetectionScene& detection_scene() const;

 private:
  const Model& model_;
  const camera::PinholeCamera& camera_;
  const PreparedFrame& prepared_;
  const FrameParams& params_;
  PoseJudge judge_;
  mutable std::unique_ptr<DetectionScene> detection_scene_;
};

}  // namespace tofnav::pose
