#include "pose/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

#include "pose/evaluation.hpp"
#include "pose/mixed_pixels.hpp"
#include "pose/render.hpp"

namespace tofnav::pose {
namespace {

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180.0 / std::numbers::pi;
}

/// Constant-velocity extrapolation of the model centre and orientation by `s` steps.
Eigen::Isometry3d extrapolate(const Model& model, const Eigen::Isometry3d& previous,
                              const Eigen::Isometry3d& last, double s) {
  const Eigen::Vector3d c_prev = previous * model.centre, c_last = last * model.centre;
  const Eigen::AngleAxisd delta(last.linear() * previous.linear().transpose());
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(delta.angle() * s, delta.axis()).toRotationMatrix() * last.linear();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = c_last + s * (c_last - c_prev) - r * model.centre;
  return out;
}

/// Depth noise (mm, 1 sigma) of this frame as a function of depth: the median absolute
/// second difference of depth along rows at spread-out pixels, per 100 mm depth bin (robust
/// to edges; sqrt(6) relates it to sigma). ToF noise grows with distance and falls with
/// amplitude: a far, dark wall must not set the tolerance for an instrument at arm's length.
class NoiseProfile {
 public:
  explicit NoiseProfile(const camera::OrganizedCloud& cloud) {
    const int step = std::max(1, static_cast<int>(cloud.points.size() / 4000));
    std::vector<std::vector<float>> bins(kBins);
    for (std::size_t i = 1; i + 1 < cloud.points.size(); i += static_cast<std::size_t>(step)) {
      const float a = cloud.points[i - 1].z(), b = cloud.points[i].z(), c = cloud.points[i + 1].z();
      if (!(a == a && b == b && c == c)) continue;
      const int bin = std::clamp(static_cast<int>(b / kBinMm), 0, kBins - 1);
      bins[static_cast<std::size_t>(bin)].push_back(std::abs(a - 2.0f * b + c));
    }
    for (int k = 0; k < kBins; ++k) {
      auto& d = bins[static_cast<std::size_t>(k)];
      count_[k] = static_cast<int>(d.size());
      if (d.size() < 8) continue;
      std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
      sigma_[k] = 1.4826 * d[d.size() / 2] / std::sqrt(6.0);
    }
  }
  /// The noise at depth z: the nearest bins with enough samples (0 when none).
  double at(double z_mm) const {
    const int bin = std::clamp(static_cast<int>(z_mm / kBinMm), 0, kBins - 1);
    for (int r = 0; r < kBins; ++r) {
      double sum = 0;
      int n = 0;
      for (int k : {bin - r, bin + r}) {
        if (k < 0 || k >= kBins || count_[k] < 8) continue;
        sum += sigma_[k] * count_[k];
        n += count_[k];
        if (r == 0) break;
      }
      if (n >= 20) return sum / n;
    }
    return 0.0;
  }
  /// The noise over the working volume (depth <= max_mm), sample-weighted.
  double within(double max_mm) const {
    double sum = 0;
    int n = 0;
    for (int k = 0; k < kBins && k * kBinMm < max_mm; ++k) {
      if (count_[k] < 8) continue;
      sum += sigma_[k] * count_[k];
      n += count_[k];
    }
    return n > 0 ? sum / n : 0.0;
  }

 private:
  static constexpr int kBins = 40;
  static constexpr float kBinMm = 100;
  double sigma_[kBins] = {};
  int count_[kBins] = {};
};

}  // namespace

InstrumentTracker::InstrumentTracker(std::shared_ptr<const Model> model,
                                     const TrackerParams& params)
    : model_(std::move(model)), params_(params), temporal_(params.temporal) {
  if (!model_ || model_->points.empty()) {
    throw std::invalid_argument("InstrumentTracker: empty model");
  }
}

void InstrumentTracker::reset() {
  temporal_.reset();
  forget_pose();
}

void InstrumentTracker::forget_pose() {
  tentative_.clear();
  last_.reset();
  previous_.reset();
}

std::string_view InstrumentTracker::shape_rejection(const IcpResult& icp,
                                                    const Verification& v) const {
  if (v.in_view < params_.min_facing_share * static_cast<double>(model_->verify_points.size()))
    return "in view";
  if (icp.inliers < params_.icp.min_inliers) return "inliers";
  if (v.support_share < params_.min_support_share) return "support";
  if (v.violation_share > params_.max_violation_share) return "violation";
  // Measured (>= 0) only when the test is on.
  if (v.raw_violation_share > params_.max_raw_violation_share) return "raw violation";
  if (v.contour_share < params_.min_contour_share) return "contour";
  if (v.contour < params_.min_contour_points * v.facing) return "contour points";
  if (v.normal_spread <
      (denoised_ ? params_.min_normal_spread_smoothed : params_.min_normal_spread))
    return "normal spread";
  if ((icp.model_to_camera * model_->centre).z() > params_.max_depth_mm) return "depth";
  if (icp.rms_mm > params_.max_rms_mm) return "rms";
  if (v.misaligned_share > params_.max_misaligned_share) return "misaligned";
  return {};
}

bool InstrumentTracker::shape_ok(const IcpResult& icp, const Verification& v) const {
  return shape_rejection(icp, v).empty();
}

std::string_view InstrumentTracker::rejection(const IcpResult& icp, const Verification& v) const {
  if (const std::string_view shape = shape_rejection(icp, v); !shape.empty()) return shape;
  if (v.score < (denoised_ ? params_.min_score_smoothed : params_.min_score)) return "score";
  if (!anchor_ok(v)) return "anchor";
  return {};
}

bool InstrumentTracker::accept(const IcpResult& icp, const Verification& v) const {
  return rejection(icp, v).empty();
}

bool InstrumentTracker::tentative(const IcpResult& icp, const Verification& v) const {
  const double n = model_->anchor_verify_points;
  const bool anchor =
      anchor_ok(v) || (v.anchor_in_view >= params_.min_anchor_facing * n &&
                       v.anchor_score >= params_.confirm_min_anchor_score &&
                       v.anchor_supported >= params_.confirm_min_anchor_support * n);
  return shape_ok(icp, v) && v.score >= params_.confirm_min_score && anchor;
}

bool InstrumentTracker::same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const {
  // The evaluation's criterion, about the model's reference point.
  const Eigen::Translation3d centre(model_->centre);
  const PoseError e = pose_error(a * centre, b * centre, model_->symmetry_axis);
  return e.centre_mm <= params_.confirm_mm && e.axis_deg <= params_.confirm_deg;
}

bool InstrumentTracker::other_end(const Eigen::Isometry3d& pose,
                                  const Eigen::Vector3d& axis_camera) const {
  return (pose.linear() * model_->symmetry_axis).dot(axis_camera) < 0;
}

bool InstrumentTracker::anchor_ok(const Verification& v) const {
  const double n = model_->anchor_verify_points;
  if (n == 0) return true;
  if (v.anchor_in_view < params_.min_anchor_facing * n) return false;  // out of view
  const bool hidden = v.anchor_occluded >= params_.min_anchor_occluded * v.anchor_facing;
  if (!hidden) {
    const bool relaxed = denoised_ && tracking_path_;
    return v.anchor_score >=
               (relaxed ? params_.min_anchor_score_smoothed : params_.min_anchor_score) &&
           v.anchor_supported >=
               (relaxed ? params_.min_anchor_support_smoothed : params_.min_anchor_support) * n;
  }
  // Hidden behind an occluder: most of it occluded, (almost) nothing seen through it.
  // The rest of the model must then agree all the better (a pose pushed behind the scene
  // hides its anchor too, but sees through elsewhere).
  return v.anchor_occluded_near <= params_.hidden_anchor_max_near * v.anchor_occluded &&
         v.anchor_violated + v.anchor_misaligned <= 0.05 * v.anchor_facing &&
         v.violation_share <= params_.hidden_anchor_max_violation &&
         v.score >= params_.hidden_anchor_min_score &&
         v.contour_share >= params_.hidden_anchor_min_contour;
}

std::pair<VerifyParams, double> InstrumentTracker::verify_setup(
    const Eigen::Isometry3d& model_to_camera, double rms_mm) const {
  // The tolerance follows the measured noise (ICP residual) where it is larger.
  const double z = std::max(1.0, (model_to_camera * model_->centre).z());
  VerifyParams vp = params_.verify;
  vp.self_occlusion = true;
  vp.discontinuity_neutral = denoised_;
  if (noise_) {
    const double noise = noise_(z);
    vp.tolerance_mm = std::max(saved_tolerance_mm_, 3.0 * noise);
    // Measured normals over a baseline that the noise does not swamp.
    vp.normal_baseline_mm = std::max(vp.normal_baseline_mm, params_.normal_baseline_noise * noise);
  }
  const double base = vp.tolerance_mm + vp.tolerance_rel * z;
  const double scale = std::max(1.0, params_.noise_tolerance_factor * rms_mm / base);
  return {vp, scale};
}

Verification InstrumentTracker::verify(const IcpResult& icp, const camera::OrganizedCloud& cloud,
                                       const camera::PinholeCamera& camera) const {
  const auto [vp, scale] = verify_setup(icp.model_to_camera, icp.rms_mm);
  Verification v =
      verify_pose(*model_, model_->verify_points, icp.model_to_camera, cloud, camera, vp, scale);
  if (denoised_ && raw_ != nullptr && params_.max_raw_violation_share > 0) {
    VerifyParams strict = params_.verify;
    strict.tolerance_mm = saved_tolerance_mm_;
    strict.self_occlusion = true;
    strict.min_normal_agreement = -2;  // no normals: the violations alone
    const Verification r =
        verify_pose(*model_, model_->verify_points, icp.model_to_camera, *raw_, camera, strict);
    v.raw_violation_share = r.violation_share;
  }
  return v;
}

std::optional<InstrumentTracker::Slid> InstrumentTracker::slide(const IcpResult& icp,
                                                                const Verification& verification,
                                                                const camera::OrganizedCloud& cloud,
                                                                const camera::PinholeCamera& camera,
                                                                const Slide& refine_locked) const {
  if (!model_->symmetric || params_.slide_step_mm <= 0 || icp.inliers < params_.icp.min_inliers) {
    return std::nullopt;
  }
  // Along the image-plane part of the axis: the depth is ICP's to measure (an end-on view's
  // axis is nearly the line of sight, and a search along it moved the pose in depth by the
  // noise of the evidence).
  const Eigen::Vector3d centre = icp.model_to_camera * model_->centre;
  const Eigen::Vector3d sight = centre.normalized();
  const Eigen::Vector3d axis = (icp.model_to_camera.linear() * model_->symmetry_axis).normalized();
  const Eigen::Vector3d across = axis - axis.dot(sight) * sight;
  const double sine = across.norm();
  const int steps = static_cast<int>(params_.slide_range_mm * sine / params_.slide_step_mm);
  if (steps < 1) return std::nullopt;
  const Eigen::Vector3d u = across / sine;
  const auto shifted = [&](double d) {
    Eigen::Isometry3d p = icp.model_to_camera;
    p.pretranslate(d * u);
    return p;
  };
  const auto [vp, scale] = verify_setup(icp.model_to_camera, icp.rms_mm);
  const double own = verification.rank();
  double best = own, best_d = 0;
  for (int k = -steps; k <= steps; ++k) {
    if (k == 0) continue;
    const double d = k * params_.slide_step_mm;
    const double r =
        verify_pose(*model_, model_->verify_points, shifted(d), cloud, camera, vp, scale).rank();
    if (r > best) best = r, best_d = d;
  }
  if (best < own + params_.slide_min_gain) return std::nullopt;
  const IcpResult locked = refine_locked(shifted(best_d), u);
  if (locked.inliers < params_.icp.min_inliers) return std::nullopt;
  // The axial position is the anchor's to decide: it must be seen there, not hidden.
  const Verification v = verify(locked, cloud, camera);
  const bool anchor_seen =
      v.anchor_facing > 0 && v.anchor_occluded < params_.min_anchor_occluded * v.anchor_facing;
  if (!anchor_seen || v.rank() < own + params_.slide_min_gain) return std::nullopt;
  return Slid{locked, v};
}

PoseResult InstrumentTracker::process(const camera::OrganizedCloud& raw_cloud,
                                      const camera::PinholeCamera& depth_camera, double t_ms,
                                      const FrameHints& hints) {
  const auto start = std::chrono::steady_clock::now();
  PoseResult out;
  if (raw_cloud.width != depth_camera.width || raw_cloud.height != depth_camera.height) {
    throw std::invalid_argument("InstrumentTracker: cloud and camera sizes differ");
  }
  if (hints.foreground != nullptr && hints.foreground->size() != raw_cloud.points.size()) {
    throw std::invalid_argument("InstrumentTracker: foreground mask size differs from the cloud");
  }
  // Tolerances follow the measured noise of this frame (ToF sensors differ by 10x), in
  // the working volume; each pose is verified with the noise at its own depth. A noisy
  // frame is smoothed first (edge-preserving), and the tolerances follow the noise left.
  const NoiseProfile profile(raw_cloud);
  double noise = profile.within(params_.max_depth_mm);
  const double raw_noise = noise;
  camera::OrganizedCloud smoothed, averaged, unmixed, unmoved;
  // The frame as measured, or with its mixed pixels moved (TrackerParams::move_mixed_pixels).
  const camera::OrganizedCloud* measured = &raw_cloud;
  double noise_scale = 1.0;
  if (params_.denoise_above_mm > 0 && noise > params_.denoise_above_mm) {
    const auto noise_at = [&profile](double z) { return profile.at(z); };
    if (params_.temporal.frames > 1) averaged = temporal_.apply(raw_cloud, t_ms, noise_at);
    if (params_.move_mixed_pixels) {
      if (averaged.points.empty()) {
        unmixed = raw_cloud;
        out.mixed_pixels = static_cast<int>(
            move_to_front(unmixed, mixed_pixels(unmixed, noise_at, params_.mixed)));
        measured = &unmixed;
      } else {
        if (params_.unmoved_fallback) unmoved = averaged;
        out.mixed_pixels = static_cast<int>(move_to_front(
            averaged, mixed_pixels(averaged, noise_at, params_.mixed, temporal_.counts())));
      }
    }
    noise_scale = denoised_noise_factor(params_.denoise);
    if (averaged.points.empty()) {
      smoothed = denoise_depth(*measured, noise_at, params_.denoise);
    } else {
      // Pixels averaged over the whole window are smoothed less (less noise left to smooth,
      // the detail of a cup a few pixels wide kept). The tolerances follow the larger noise
      // left: of one frame smoothed, or of the window's mean smoothed less.
      const std::span<const std::uint8_t> counts = temporal_.counts();
      std::vector<std::uint8_t> full(counts.size()), partial(counts.size());
      for (std::size_t i = 0; i < counts.size(); ++i) {
        full[i] = counts[i] >= temporal_.window();
        partial[i] = !full[i];
      }
      smoothed = denoise_depth(averaged, noise_at, params_.denoise, partial);
      const camera::OrganizedCloud fine =
          denoise_depth(averaged, noise_at, params_.denoise_averaged, full);
      for (std::size_t i = 0; i < counts.size(); ++i) {
        if (full[i]) smoothed.points[i] = fine.points[i];
      }
      noise_scale = std::max(noise_scale, denoised_noise_factor(params_.denoise_averaged) /
                                              std::sqrt(temporal_.window()));
    }
    noise *= noise_scale;
  } else {
    temporal_.reset();
  }
  const camera::OrganizedCloud& fit_cloud =
      averaged.points.empty() || !params_.icp_on_averaged ? *measured : averaged;
  const camera::OrganizedCloud& cloud = smoothed.points.empty() ? raw_cloud : smoothed;
  raw_ = &raw_cloud;
  noise_ = [&profile, noise_scale](double z) { return noise_scale * profile.at(z); };
  out.denoised = denoised_ = !smoothed.points.empty();
  TrackerParams tuned = params_;
  tuned.verify.tolerance_mm = std::max(params_.verify.tolerance_mm, 3.0 * noise);
  tuned.icp.min_gate_mm = std::max(params_.icp.min_gate_mm, 3.0 * noise);
  tuned.icp.initial_gate_mm = std::max(params_.icp.initial_gate_mm, 6.0 * noise);
  const TrackerParams saved = params_;
  saved_tolerance_mm_ = params_.verify.tolerance_mm;
  params_ = tuned;
  // ICP: on the raw depth of a smoothed frame (TrackerParams::icp_on_raw). Its residual,
  // noise-dominated there, is reported scaled as the smoothing scales the noise: what the
  // verification's tolerance and max_rms_mm expect. (Measured on the smoothed depth instead,
  // the flattened inside of a cup seen from its opening left 4.5-6 mm at the true pose.)
  IcpParams raw_icp = params_.icp;
  raw_icp.min_gate_mm = std::max(saved.icp.min_gate_mm, 3.0 * raw_noise);
  raw_icp.initial_gate_mm = std::max(saved.icp.initial_gate_mm, 6.0 * raw_noise);
  raw_icp.incidence_weight = denoised_ && params_.incidence_weight_smoothed;
  if (denoised_) raw_icp.silhouette_cos = params_.silhouette_cos_smoothed;
  if (denoised_) raw_icp.free_space_reach_px = params_.free_space_reach_smoothed;
  // The cloud ICP fits, before its mixed pixels were moved (TrackerParams::unmoved_fallback);
  // nullptr when none were moved in it.
  const camera::OrganizedCloud* fit_unmoved = nullptr;
  if (params_.unmoved_fallback) {
    if (&fit_cloud == &averaged && !unmoved.points.empty()) fit_unmoved = &unmoved;
    if (&fit_cloud == &unmixed) fit_unmoved = &raw_cloud;
  }
  // `quick`: a few iterations on the verification points (a detection's candidates).
  const auto refine_with = [&](const camera::OrganizedCloud& fit, const Eigen::Isometry3d& from,
                               const Eigen::Vector3d& locked, bool quick, bool free_space) {
    const bool raw = denoised_ && params_.icp_on_raw;
    IcpParams p = raw ? raw_icp : params_.icp;
    if (!free_space) p.free_space_reach_px = params_.icp.free_space_reach_px;
    p.locked_direction = locked;
    if (quick) p.max_iterations = std::min(p.max_iterations, params_.slide_candidate_iterations);
    IcpResult r = refine_icp(*model_, from, raw ? fit : cloud, depth_camera, p, nullptr,
                             quick ? &model_->verify_points : nullptr);
    if (raw) r.rms_mm *= noise_scale;
    return r;
  };
  const Refine refine = [&](const Eigen::Isometry3d& from) {
    return refine_with(fit_cloud, from, Eigen::Vector3d::Zero(), false, true);
  };
  const Refine refine_flip = [&](const Eigen::Isometry3d& from) {
    return refine_with(fit_cloud, from, Eigen::Vector3d::Zero(), false,
                       params_.free_space_in_flip_check);
  };
  const Slide refine_locked = [&](const Eigen::Isometry3d& from, const Eigen::Vector3d& locked) {
    return refine_with(fit_cloud, from, locked, false, true);
  };
  const Slide refine_locked_quick = [&](const Eigen::Isometry3d& from,
                                        const Eigen::Vector3d& locked) {
    return refine_with(fit_cloud, from, locked, true, true);
  };
  const bool sliding = denoised_ && params_.slide_search;
  auto finish = [&](const IcpResult& icp, const Verification& v, TrackStatus status,
                    bool slid = false) {
    out.status = status;
    out.model_to_camera = icp.model_to_camera;
    out.axis_camera = (icp.model_to_camera.linear() * model_->symmetry_axis).normalized();
    out.score = v.score;
    out.inlier_rms_mm = icp.rms_mm;
    out.inliers = icp.inliers;
    out.verification = v;
    out.slid = slid;
    out.rejected = status == TrackStatus::tracking ? std::string_view{} : rejection(icp, v);
  };

  // 1. Track: ICP from the predictions, the first verified one wins.
  std::vector<Eigen::Isometry3d> predictions;
  if (hints.predicted_model_to_camera) predictions.push_back(*hints.predicted_model_to_camera);
  if (last_ && previous_ && last_t_ms_ > previous_t_ms_) {
    const double s = std::clamp((t_ms - last_t_ms_) / (last_t_ms_ - previous_t_ms_), 0.0, 3.0);
    predictions.push_back(extrapolate(*model_, *previous_, *last_, s));
  }
  if (last_) predictions.push_back(*last_);
  bool tracked = false;
  tracking_path_ = true;
  for (std::size_t k = 0; k < predictions.size(); ++k) {
    const Eigen::Isometry3d& prediction = predictions[k];
    IcpResult icp = refine(prediction);
    const auto jumped_from_prediction = [&] {
      const Eigen::Vector3d moved =
          icp.model_to_camera * model_->centre - prediction * model_->centre;
      return moved.norm() > params_.max_track_step_mm ||
             angle_deg(icp.model_to_camera.linear(), prediction.linear()) >
                 params_.max_track_step_deg;
    };
    bool jumped = jumped_from_prediction();
    Verification v = jumped ? Verification{} : verify(icp, cloud, depth_camera);
    bool slid = false;
    if (sliding && params_.slide_search_tracked && !jumped && !accept(icp, v)) {
      // A tracked pose that fails: slid along its axis?
      if (std::optional<Slid> moved = slide(icp, v, cloud, depth_camera, refine_locked)) {
        icp = moved->icp;
        slid = true;
        jumped = jumped_from_prediction();
        v = jumped ? Verification{} : moved->verification;
      }
    }
    if (!jumped && fit_unmoved != nullptr && rejection(icp, v) == "raw violation") {
      // The fit to the depth with its mixed pixels moved is contradicted by the frame as
      // measured: the fit to the depth as averaged, unmoved, when that verifies.
      const IcpResult moved_fit = icp;
      icp = refine_with(*fit_unmoved, prediction, Eigen::Vector3d::Zero(), false, true);
      if (jumped_from_prediction()) {
        icp = moved_fit;
      } else if (const Verification w = verify(icp, cloud, depth_camera); accept(icp, w)) {
        v = w;
      } else {
        icp = moved_fit;
      }
    }
    if (!jumped && accept(icp, v)) {
      finish(icp, v, TrackStatus::tracking, slid);
      tracked = true;
      break;
    }
    if (hints.report_prediction && k == 0) {
      finish(icp, v, TrackStatus::unverified);
      if (jumped) out.rejected = "track step";
    }
  }

  tracking_path_ = false;

  // 2. Re-detect (restricted to the foreground when there is one, then without it).
  std::vector<Eigen::Isometry3d> opposite;
  // Detected candidates short of verification, for the confirmation over frames.
  const bool confirming = denoised_ && params_.confirm_frames > 0;
  std::vector<IcpResult> near;
  std::vector<Tentative> chained;
  if (!tracked && hints.allow_detection) {
    out.redetected = true;
    bool have_pose = false;
    const int masks = hints.foreground != nullptr && !hints.foreground_only ? 2 : 1;
    const int rounds =
        std::max(1, denoised_ ? params_.detection_rounds_smoothed : params_.detection_rounds);
    for (int attempt = 0; attempt < masks * rounds && !tracked; ++attempt) {
      // With a foreground: first the foreground alone, then the whole cloud.
      const auto* mask = attempt < rounds || hints.foreground_only ? hints.foreground : nullptr;
      DetectorParams detector = params_.detector;
      detector.max_depth_mm = std::min(detector.max_depth_mm, params_.max_depth_mm);
      detector.seed += static_cast<std::uint64_t>(attempt) * 7919u + ++detections_;
      if (sliding && params_.slide_search_candidates) {
        detector.adjust = [&](const IcpResult& icp) {
          const std::optional<Slid> moved = slide(icp, verify(icp, cloud, depth_camera), cloud,
                                                  depth_camera, refine_locked_quick);
          return moved ? moved->icp : icp;
        };
      }
      detector.accept = [&](const IcpResult& icp) {
        const Verification v = verify(icp, cloud, depth_camera);
        if (accept(icp, v)) return true;
        if (confirming && tentative(icp, v)) near.push_back(icp);
        return false;
      };
      Detection d = detect(*model_, cloud, depth_camera, detector, params_.normals, params_.icp,
                           params_.verify, mask);
      if (!d.found) continue;
      // Its candidates with the other end where its pose has one: the alternatives of the
      // end-over-end check (a turn about a fixed pivot does not reach an alternative tilted
      // or shifted from it).
      const Eigen::Vector3d found_axis = d.model_to_camera.linear() * model_->symmetry_axis;
      opposite.clear();
      for (const CandidatePose& c : d.candidates) {
        if (other_end(c.refined, found_axis)) opposite.push_back(c.refined);
      }
      // The detector polishes its candidates briefly; the pose it keeps gets a full ICP (a
      // first acquisition of a moving cup was 10+ deg off after the short polish).
      if (const IcpResult full = refine(d.icp.model_to_camera);
          full.inliers >= params_.icp.min_inliers) {
        d.icp = full;
      }
      Verification v = verify(d.icp, cloud, depth_camera);
      const std::optional<Slid> moved =
          sliding ? slide(d.icp, v, cloud, depth_camera, refine_locked) : std::nullopt;
      if (moved) {
        d.icp = moved->icp;
        v = moved->verification;
      }
      if (accept(d.icp, v)) {
        finish(d.icp, v, TrackStatus::tracking, moved.has_value());
        tracked = true;
      } else if (!have_pose) {
        finish(d.icp, v, TrackStatus::unverified, moved.has_value());
        have_pose = true;
      }
    }
  }

  // 2b. Confirmation over frames: a tentative candidate that earlier frames had too.
  // The chains are kept on a verified frame too: a wrong end verified once must not break
  // the true pose's chain.
  if (!near.empty()) {
    for (const IcpResult& candidate : near) {
      int frames = 1;
      for (const Tentative& t : tentative_) {
        if (same_pose(t.pose, candidate.model_to_camera)) frames = std::max(frames, t.frames + 1);
      }
      auto same = std::find_if(chained.begin(), chained.end(), [&](const Tentative& t) {
        return same_pose(t.pose, candidate.model_to_camera);
      });
      if (same == chained.end()) {
        chained.push_back({candidate.model_to_camera, frames});
      } else if (frames > same->frames) {
        *same = {candidate.model_to_camera, frames};
      }
    }
    const auto best = std::max_element(
        chained.begin(), chained.end(),
        [](const Tentative& a, const Tentative& b) { return a.frames < b.frames; });
    if (!tracked && best->frames >= params_.confirm_frames) {
      const IcpResult full = refine(best->pose);
      const Verification checked = verify(full, cloud, depth_camera);
      if (same_pose(full.model_to_camera, best->pose) && tentative(full, checked)) {
        finish(full, checked, TrackStatus::tracking);
        out.confirmed = tracked = true;
        opposite.clear();
      }
    }
  }

  // 2c. On a noisy sensor, a detection's other end is searched for around it: the detection
  // stops at the first candidate that verifies, and an end-on view's wrong end often is one,
  // while the true end, 15-25 deg and 30 mm away, is beyond ICP's reach from the plain turn.
  if (tracked && out.redetected && denoised_ && params_.focused_flip_search) {
    ModelDepth silhouette;
    render_model_depth(*model_, out.model_to_camera, depth_camera, silhouette);
    if (silhouette.width > 0 && silhouette.height > 0) {
      std::vector<std::uint8_t> around(cloud.points.size(), 0);
      const int mx = silhouette.width / 2 + 2, my = silhouette.height / 2 + 2;
      for (int y = std::max(0, silhouette.y0 - my);
           y < std::min(cloud.height, silhouette.y0 + silhouette.height + my); ++y) {
        for (int x = std::max(0, silhouette.x0 - mx);
             x < std::min(cloud.width, silhouette.x0 + silhouette.width + mx); ++x) {
          around[static_cast<std::size_t>(y) * cloud.width + x] = 1;
        }
      }
      const Eigen::Vector3d found_axis = out.axis_camera;
      DetectorParams detector = params_.detector;
      detector.max_depth_mm = std::min(detector.max_depth_mm, params_.max_depth_mm);
      detector.seed += 104729u + ++detections_;
      detector.accept = [&](const IcpResult& icp) {
        return other_end(icp.model_to_camera, found_axis) &&
               accept(icp, verify(icp, cloud, depth_camera));
      };
      const Detection other = detect(*model_, cloud, depth_camera, detector, params_.normals,
                                     params_.icp, params_.verify, &around);
      std::vector<const CandidatePose*> turned;
      for (const CandidatePose& c : other.candidates) {
        if (other_end(c.refined, found_axis)) turned.push_back(&c);
      }
      std::sort(turned.begin(), turned.end(),
                [](const CandidatePose* a, const CandidatePose* b) { return a->rank > b->rank; });
      // The three best first, in rank order.
      for (std::size_t k = std::min<std::size_t>(turned.size(), 3); k-- > 0;) {
        opposite.insert(opposite.begin(), turned[k]->refined);
      }
    }
  }

  // 3. The end-over-end check: on every detection, and now and then while tracking.
  if (tracked && params_.flip_check_every > 0 &&
      (out.redetected || ++tracked_since_flip_check_ >= params_.flip_check_every)) {
    tracked_since_flip_check_ = 0;
    const auto [vp, scale] = verify_setup(out.model_to_camera, out.inlier_rms_mm);
    // After a detection, its candidates with the other end are alternatives too.
    const std::span<const Eigen::Isometry3d> alternatives(
        opposite.data(), out.redetected ? std::min<std::size_t>(opposite.size(), 7) : 0);
    const std::optional<FlipCheck> flip = check_flip(
        *model_, out.model_to_camera, cloud, depth_camera, vp, refine_flip, scale, alternatives);
    if (flip) out.flip_ratio = flip->ratio();
    if (!flip) {
      tracked = false;  // no depth evidence of its own
    } else if (out.redetected) {
      if (flip->ratio() >= params_.switch_flip_ratio) {
        // The other end explains the depth clearly better: the detection took the wrong end.
        const IcpResult& turned = flip->best;
        if (const Verification v = verify(turned, cloud, depth_camera); accept(turned, v)) {
          finish(turned, v, TrackStatus::tracking);
          out.flip_ratio = 1.0 / flip->ratio();
          out.flipped = true;
        } else {
          tracked = false;
        }
      } else if (flip->ratio() >= params_.max_flip_ratio) {
        // The depth alone cannot tell the ends apart; the silhouette may (a free-standing
        // instrument's outline against its background): detection's rank decides when it
        // clearly prefers the pose.
        // A pose the slide search placed must at least explain the depth as well as its turn
        // does: it was moved to where the evidence is best, its turn was not (at 700 mm a pose
        // turned end over end, its cup on the handle, turn ratio 1.14, won the ranks and was
        // held five frames).
        const double own_rank = detection_rank(*model_, flip->own_verification);
        const double other_rank = detection_rank(*model_, flip->best_verification);
        if ((out.slid && flip->ratio() >= 1.0) ||
            !(own_rank > 0 && other_rank < params_.max_flip_ratio * own_rank)) {
          tracked = false;
        }
      }
    } else if (flip->ratio() >= params_.max_tracked_flip_ratio) {
      tracked = false;  // tracking followed the wrong end: re-detect
      last_.reset();
    }
    if (!tracked) {
      out.status = TrackStatus::unverified;
      out.rejected = flip ? "flip" : "no flip evidence";
    }
  }

  // The confirmation's memory: this frame's tentative poses, and its verified one.
  tentative_.clear();
  if (confirming) tentative_ = std::move(chained);
  if (tracked) tentative_.push_back({out.model_to_camera, std::max(1, params_.confirm_frames)});
  if (tracked) {
    if (out.redetected) {
      previous_.reset();
    } else {
      previous_ = last_;
      previous_t_ms_ = last_t_ms_;
    }
    last_ = out.model_to_camera;
    last_t_ms_ = t_ms;
  } else {
    previous_.reset();  // no velocity across a gap; the last pose stays a prediction
  }
  params_ = saved;
  noise_ = nullptr;
  raw_ = nullptr;
  out.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace tofnav::pose
