#include "pose/detect_step.hpp"

#include <algorithm>

#include "pose/slide.hpp"

namespace tofnav::pose {
namespace {

/// The detector polishes its candidates briefly; the pose it keeps gets a full ICP (a first
/// acquisition of a moving cup was 10+ deg off after the short polish), then the slide search.
PoseCandidate polish(const TrackFrame& frame, const IcpResult& found) {
  IcpResult icp = found;
  if (const IcpResult full = frame.refine(found.model_to_camera);
      full.inliers >= frame.params().icp.min_inliers) {
    icp = full;
  }
  PoseCandidate c = frame.verified(icp);
  if (frame.noisy() && frame.params().noisy.slide.enabled) {
    if (std::optional<PoseCandidate> moved = slide(frame, c, false)) c = *moved;
  }
  return c;
}

/// One detection round over `mask` (nullptr: the whole cloud).
Detection detect_round(const TrackFrame& frame, const std::vector<std::uint8_t>* mask,
                       std::uint64_t seed, bool confirming, bool give_up,
                       std::vector<IcpResult>& tentative) {
  const TrackerParams& p = frame.params();
  DetectorParams detector = detector_params(p, seed);
  if (!give_up) detector.give_up_iterations = 0;
  if (frame.noisy() && p.noisy.slide.enabled && p.noisy.slide.on_candidates) {
    detector.adjust = [&frame](const IcpResult& icp) {
      const std::optional<PoseCandidate> moved = slide(frame, frame.verified(icp), true);
      return moved ? moved->icp : icp;
    };
  }
  detector.accept = [&](const IcpResult& icp) {
    const Verification v = frame.verify(icp);
    if (frame.judge().accept(icp, v, PoseOrigin::detected)) return true;
    if (confirming && frame.judge().tentative(icp, v)) tentative.push_back(icp);
    return false;
  };
  return detect(frame.model(), frame.detection_scene(), frame.camera(), detector, p.icp, p.verify,
                mask);
}

}  // namespace

bool other_end(const Model& model, const Eigen::Isometry3d& pose, const Eigen::Vector3d& axis) {
  return (pose.linear() * model.symmetry_axis).dot(axis) < 0;
}

DetectorParams detector_params(const TrackerParams& params, std::uint64_t seed) {
  DetectorParams detector = params.detector;
  detector.max_depth_mm = std::min(detector.max_depth_mm, params.max_depth_mm);
  detector.seed += seed;
  return detector;
}

DetectOutcome detect_pose(const TrackFrame& frame, const FrameHints& hints,
                          std::uint64_t& detections, bool confirming, bool give_up, bool recent) {
  const TrackerParams& p = frame.params();
  DetectOutcome out;
  const int masks = hints.foreground != nullptr && !hints.foreground_only ? 2 : 1;
  const int rounds = std::max({1, p.detection_rounds, recent ? p.recent_detection_rounds : 0});
  for (int attempt = 0; attempt < masks * rounds; ++attempt) {
    // With a foreground: first the foreground alone, then the whole cloud.
    const auto* mask = attempt < rounds || hints.foreground_only ? hints.foreground : nullptr;
    const std::uint64_t seed = static_cast<std::uint64_t>(attempt) * 7919u + ++detections;
    const Detection d = detect_round(frame, mask, seed, confirming, give_up, out.tentative);
    // No evidence of the instrument: this round is the last over its mask.
    if (d.gave_up) attempt = attempt < rounds ? rounds - 1 : masks * rounds;
    if (!d.found) continue;
    // Its candidates with the other end where its pose has one: the alternatives of the
    // end-over-end check (a turn about a fixed pivot does not reach an alternative tilted or
    // shifted from it).
    const Eigen::Vector3d found_axis = d.model_to_camera.linear() * frame.model().symmetry_axis;
    out.opposite.clear();
    for (const CandidatePose& c : d.candidates) {
      if (other_end(frame.model(), c.refined, found_axis)) out.opposite.push_back(c.refined);
    }
    const PoseCandidate c = polish(frame, d.icp);
    if (frame.accept(c, PoseOrigin::detected)) {
      out.report = Reported{c, TrackStatus::tracking, Rejection::none};
      break;
    }
    if (!out.report) {
      out.report = Reported{c, TrackStatus::unverified, frame.judge(c, PoseOrigin::detected)};
    }
  }
  return out;
}

}  // namespace tofnav::pose
