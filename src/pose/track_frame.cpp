#include "pose/track_frame.hpp"

#include <algorithm>

#include "pose/detector.hpp"

namespace tofnav::pose {

FrameParams frame_params(const TrackerParams& params, const PreparedFrame& frame) {
  FrameParams f{params, acceptance_figures(params, frame.smoothed), params.icp,
                params.verify.tolerance_mm};
  f.params.accept = f.accept.detected;
  if (frame.smoothed) {
    f.params.detection_rounds = params.noisy.detection_rounds;
    f.params.detector.give_up_keep_share = params.noisy.give_up_keep_share;
    f.params.verify.grazing_cos = params.noisy.grazing_cos;
  }
  const double noise = frame.noise_mm(), raw_noise = frame.raw_noise_mm;
  f.params.verify.tolerance_mm = std::max(params.verify.tolerance_mm, 3.0 * noise);
  f.params.icp.min_gate_mm = std::max(params.icp.min_gate_mm, 3.0 * noise);
  f.params.icp.initial_gate_mm = std::max(params.icp.initial_gate_mm, 6.0 * noise);
  // ICP on the raw depth of a smoothed frame (NoisyParams::icp_on_raw), gated at the noise as
  // measured, with the free-space pairs.
  f.fit_icp = f.params.icp;
  f.fit_icp.min_gate_mm = std::max(params.icp.min_gate_mm, 3.0 * raw_noise);
  f.fit_icp.initial_gate_mm = std::max(params.icp.initial_gate_mm, 6.0 * raw_noise);
  if (frame.smoothed) f.fit_icp.free_space_reach_px = params.noisy.free_space_reach_px;
  return f;
}

DetectionScene& TrackFrame::detection_scene() const {
  if (!detection_scene_) {
    detection_scene_ = std::make_unique<DetectionScene>(cloud(), camera_.fx, params().normals,
                                                        edge_radius_mm(model_, params().detector));
  }
  return *detection_scene_;
}

const camera::OrganizedCloud& TrackFrame::fit_cloud() const {
  return prepared_.fit_cloud(params().noisy.icp_on_averaged);
}

const camera::OrganizedCloud* TrackFrame::fit_unmoved() const {
  return params().noisy.unmoved_fallback ? prepared_.fit_unmoved(params().noisy.icp_on_averaged)
                                         : nullptr;
}

IcpResult TrackFrame::refine(const camera::OrganizedCloud& fit, const Eigen::Isometry3d& from,
                             const RefineOptions& options) const {
  // On the raw depth of a smoothed frame, its residual (noise-dominated there) is reported
  // scaled as the smoothing scales the noise: what the verification's tolerance and
  // max_rms_mm expect. (Measured on the smoothed depth instead, the flattened inside of a cup
  // seen from its opening left 4.5-6 mm at the true pose.)
  const bool raw = noisy() && params().noisy.icp_on_raw;
  IcpParams p = raw ? params_.fit_icp : params().icp;
  if (!options.free_space) p.free_space_reach_px = params().icp.free_space_reach_px;
  p.locked_direction = options.locked;
  if (options.quick) {
    p.max_iterations = std::min(p.max_iterations, params().noisy.slide.candidate_iterations);
  }
  IcpResult r = refine_icp(model_, from, raw ? fit : cloud(), camera_, p, nullptr,
                           options.quick ? &model_.verify_points : nullptr);
  if (raw) r.rms_mm *= prepared_.noise_scale;
  return r;
}

std::pair<VerifyParams, double> TrackFrame::verify_setup(const Eigen::Isometry3d& model_to_camera,
                                                         double rms_mm) const {
  // The tolerance follows the measured noise (ICP residual) where it is larger.
  const double z = std::max(1.0, (model_to_camera * model_.centre).z());
  VerifyParams vp = params().verify;
  vp.self_occlusion = true;
  vp.discontinuity_neutral = noisy();
  const double noise = prepared_.noise_at(z);
  vp.tolerance_mm = std::max(params_.base_tolerance_mm, 3.0 * noise);
  // Measured normals over a baseline that the noise does not swamp.
  vp.normal_baseline_mm =
      std::max(vp.normal_baseline_mm, params().tolerance.normal_baseline * noise);
  const double base = vp.tolerance_mm + vp.tolerance_rel * z;
  const double scale = std::max(1.0, params().tolerance.rms_factor * rms_mm / base);
  return {vp, scale};
}

Verification TrackFrame::verify(const IcpResult& icp) const {
  const auto [vp, scale] = verify_setup(icp.model_to_camera, icp.rms_mm);
  Verification v =
      verify_pose(model_, model_.verify_points, icp.model_to_camera, cloud(), camera_, vp, scale);
  if (noisy() && params().accept.max_raw_violation_share > 0) {
    // The violations a second time, on the frame as measured at the base tolerance.
    VerifyParams strict = params().verify;
    strict.tolerance_mm = params_.base_tolerance_mm;
    strict.self_occlusion = true;
    strict.min_normal_agreement = -2;  // no normals: the violations alone
    const Verification r = verify_pose(model_, model_.verify_points, icp.model_to_camera,
                                       *prepared_.raw, camera_, strict);
    v.raw_violation_share = r.violation_share;
  }
  return v;
}

}  // namespace tofnav::pose
