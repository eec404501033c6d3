#include "pose/confirmation.hpp"

#include <algorithm>

#include "pose/evaluation.hpp"

namespace tofnav::pose {

bool same_pose(const Model& model, const TrackerParams& params, const Eigen::Isometry3d& a,
               const Eigen::Isometry3d& b) {
  const Eigen::Translation3d centre(model.centre);
  const PoseError e = pose_error(a * centre, b * centre, model.symmetry_axis);
  return e.centre_mm <= params.noisy.confirm.near_mm && e.axis_deg <= params.noisy.confirm.near_deg;
}

std::vector<Confirmation::Chain> Confirmation::chain(const TrackFrame& frame,
                                                     std::span<const IcpResult> tentative) const {
  const auto same = [&frame](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    return same_pose(frame.model(), frame.params(), a, b);
  };
  std::vector<Chain> chains;
  for (const IcpResult& candidate : tentative) {
    int frames = 1;
    for (const Chain& t : last_) {
      if (same(t.pose, candidate.model_to_camera)) frames = std::max(frames, t.frames + 1);
    }
    auto it = std::find_if(chains.begin(), chains.end(),
                           [&](const Chain& t) { return same(t.pose, candidate.model_to_camera); });
    if (it == chains.end()) {
      chains.push_back({candidate.model_to_camera, frames});
    } else if (frames > it->frames) {
      *it = {candidate.model_to_camera, frames};
    }
  }
  return chains;
}

std::optional<Reported> Confirmation::confirm(const TrackFrame& frame,
                                              std::span<const Chain> chains) {
  if (chains.empty()) return std::nullopt;
  const auto best =
      std::max_element(chains.begin(), chains.end(),
                       [](const Chain& a, const Chain& b) { return a.frames < b.frames; });
  if (best->frames < frame.params().noisy.confirm.frames) return std::nullopt;
  const PoseCandidate full = frame.verified(frame.refine(best->pose));
  if (!same_pose(frame.model(), frame.params(), full.icp.model_to_camera, best->pose) ||
      !frame.judge().tentative(full.icp, full.verification)) {
    return std::nullopt;
  }
  return Reported{full, TrackStatus::tracking, Rejection::none};
}

void Confirmation::remember(std::vector<Chain> chains,
                            const std::optional<Eigen::Isometry3d>& verified, int confirm_frames) {
  last_ = std::move(chains);
  if (verified) last_.push_back({*verified, std::max(1, confirm_frames)});
}

}  // namespace tofnav::pose
