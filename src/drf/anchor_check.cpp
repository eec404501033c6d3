#include "drf/anchor_check.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Eigenvalues>

namespace tofnav::drf {
namespace {

struct Plane {
  Eigen::Vector3d point, normal;  ///< camera frame; normal towards the camera
};

/// Plane fit (PCA) over the pixels within `half` of (x, y) whose points lie within `radius_mm`
/// of the centre pixel's point; nullopt at depth edges, in sparse or noise-dominated windows.
std::optional<Plane> plane_at(const camera::OrganizedCloud& cloud, int x, int y, int half,
                              double radius_mm) {
  const Eigen::Vector3d centre = cloud.at(x, y).cast<double>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int n = 0, total = 0;
  for (int v = std::max(0, y - half); v <= std::min(cloud.height - 1, y + half); ++v)
    for (int u = std::max(0, x - half); u <= std::min(cloud.width - 1, x + half); ++u) {
      ++total;
      const Eigen::Vector3f& p = cloud.at(u, v);
      if (!camera::OrganizedCloud::valid(p)) continue;
      const Eigen::Vector3d q = p.cast<double>();
      if ((q - centre).norm() > radius_mm) continue;
      sum += q;
      outer += q * q.transpose();
      ++n;
    }
  if (n < 8 || n < total / 2) return std::nullopt;
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Matrix3d cov = outer / n - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
  if (!(lambda(0) < 0.8 * lambda(1))) return std::nullopt;
  Eigen::Vector3d normal = eig.eigenvectors().col(0);
  if (normal.dot(mean) > 0) normal = -normal;
  return Plane{mean, normal};
}

}  // namespace

const char* to_string(AnchorState state) {
  switch (state) {
    case AnchorState::capturing:
      return "capturing";
    case AnchorState::baseline:
      return "baseline";
    case AnchorState::watching:
      return "watching";
    case AnchorState::suspect:
      return "suspect";
    case AnchorState::moved:
      return "moved";
  }
  return "?";
}

void AnchorCheck::reference_unverified() {
  unverified_since_ = true;
}

void AnchorCheck::note_return(const Eigen::Isometry3d& reference_to_camera) {
  const bool returning = unverified_since_;
  unverified_since_ = false;
  const std::optional<Eigen::Isometry3d> last = last_pose_;
  last_pose_ = reference_to_camera;
  if (!returning || !last || surface_.empty()) return;
  const Eigen::Isometry3d step = last->inverse() * reference_to_camera;
  const double turn_deg = Eigen::AngleAxisd(step.linear()).angle() * 180.0 / std::numbers::pi;
  if (step.translation().norm() > params_.jump_mm || turn_deg > params_.jump_deg)
    doubt_ = std::max(0, params_.doubt_after_jump_frames);
}

void AnchorCheck::reset() {
  doubt_ = 0;
  unverified_since_ = false;
  surface_.clear();
  baseline_.clear();
  recent_.clear();
  zero_.setZero();
  beyond_ = 0;
}

bool AnchorCheck::capture(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                          const Eigen::Isometry3d& reference_to_camera, const Image8* exclude) {
  const Eigen::Vector3f origin = reference_to_camera.translation().cast<float>();
  const auto r_in = static_cast<float>(params_.inner_radius_mm);
  const auto r_out = static_cast<float>(params_.outer_radius_mm);
  std::vector<int> candidates;
  for (int i = 0; i < cloud.width * cloud.height; ++i) {
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    if (!camera::OrganizedCloud::valid(p) ||
        (exclude && exclude->pixels[static_cast<std::size_t>(i)]))
      continue;
    const float d = (p - origin).norm();
    if (d >= r_in && d <= r_out) candidates.push_back(i);
  }
  const std::size_t keep = static_cast<std::size_t>(std::max(1, params_.max_points));
  const std::size_t step = std::max<std::size_t>(1, (candidates.size() + keep - 1) / keep);
  const Eigen::Isometry3d camera_to_reference = reference_to_camera.inverse();
  std::vector<SurfacePoint> surface;
  for (std::size_t k = 0; k < candidates.size(); k += step) {
    const int x = candidates[k] % cloud.width, y = candidates[k] / cloud.width;
    const double z = cloud.at(x, y).z();
    const int half = std::clamp(
        static_cast<int>(std::lround(params_.normal_radius_mm * camera.fx / std::max(z, 1.0))), 2,
        12);
    const auto plane = plane_at(cloud, x, y, half, 1.5 * params_.normal_radius_mm);
    if (!plane) continue;
    surface.push_back(
        {camera_to_reference * plane->point, camera_to_reference.linear() * plane->normal});
  }
  if (static_cast<int>(surface.size()) < 2 * params_.min_points) return false;
  surface_ = std::move(surface);
  centroid_.setZero();
  for (const SurfacePoint& p : surface_)
    centroid_ += p.point / static_cast<double>(surface_.size());
  double ss = 0;
  for (const SurfacePoint& p : surface_) ss += (p.point - centroid_).squaredNorm();
  scale_ = std::max(1.0, std::sqrt(ss / static_cast<double>(surface_.size())));
  baseline_.clear();
  recent_.clear();
  beyond_ = 0;
  return true;
}

AnchorCheck::Fit AnchorCheck::fit(const camera::OrganizedCloud& cloud,
                                  const camera::PinholeCamera& camera,
                                  const Eigen::Isometry3d& reference_to_camera,
                                  const Image8* exclude) const {
  // Surface point p moved by the small twist [t; w] about the centroid c (DRF frame):
  // p + w x (p - c) + t; its residual along the normal n is e = n . (m - p)
  // ~ n . t + ((p - c) x n) . w (point-to-plane, linearised); w is solved as w x scale_.
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  Vector6d g = Vector6d::Zero();
  const Eigen::Isometry3d camera_to_reference = reference_to_camera.inverse();
  Fit out;
  for (const SurfacePoint& s : surface_) {
    const Eigen::Vector3d c = reference_to_camera * s.point;
    if (c.z() <= 1.0) continue;
    const Eigen::Vector2d px = camera.project(c);
    const long u = std::lround(px.x()), v = std::lround(px.y());
    if (u < 0 || v < 0 || u >= cloud.width || v >= cloud.height) continue;
    if (exclude && (*exclude)(static_cast<int>(u), static_cast<int>(v))) continue;
    const Eigen::Vector3f& m = cloud.at(static_cast<int>(u), static_cast<int>(v));
    if (!camera::OrganizedCloud::valid(m)) continue;
    const double e = s.normal.dot(camera_to_reference * m.cast<double>() - s.point);
    if (std::abs(e) > params_.gate_mm) continue;
    Vector6d j;
    j << s.normal, (s.point - centroid_).cross(s.normal) / scale_;
    h += j * j.transpose();
    g += j * e;
    ++out.points;
  }
  out.information = h;
  if (out.points < params_.min_points) return out;
  const double lambda = params_.damping * h.trace() / 6.0;
  out.twist = (h + lambda * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(g);
  return out;
}

double AnchorCheck::normal_motion_mm(const Vector6d& twist, const Eigen::Matrix<double, 6, 6>& info,
                                     int points) const {
  if (points <= 0) return 0;
  return std::sqrt(std::max(0.0, twist.dot(info * twist)) / points);
}

double AnchorCheck::degrees_of(const Vector6d& twist) const {
  return twist.tail<3>().norm() / scale_ * 180.0 / std::numbers::pi;
}

AnchorResult AnchorCheck::update(const camera::OrganizedCloud& cloud,
                                 const camera::PinholeCamera& camera,
                                 const Eigen::Isometry3d& reference_to_camera,
                                 const Image8* exclude) {
  AnchorResult r;
  if (!params_.enabled) return r;
  if (exclude && (exclude->width != cloud.width || exclude->height != cloud.height))
    exclude = nullptr;  // not this cloud's pixels
  note_return(reference_to_camera);
  if (settle_ > 0) {  // after a move: the DRF's filter settles on the new place first
    --settle_;
    return r;
  }
  if (surface_.empty()) {
    if (capture(cloud, camera, reference_to_camera, exclude)) r.state = AnchorState::baseline;
    return r;
  }
  const Fit f = fit(cloud, camera, reference_to_camera, exclude);
  r.points = f.points;
  const bool learning = static_cast<int>(baseline_.size()) < params_.baseline_frames;
  r.state = learning ? AnchorState::baseline : AnchorState::watching;
  r.frames_beyond = beyond_;
  if (f.points < params_.min_points) return r;  // too little surface in view: no verdict
  r.checked = true;
  if (learning) {
    baseline_.push_back(f.twist);
    zero_.setZero();
    for (const Vector6d& b : baseline_) zero_ += b / static_cast<double>(baseline_.size());
    return r;
  }
  recent_.push_back(f.twist);
  while (static_cast<int>(recent_.size()) > std::max(1, params_.smooth_frames)) recent_.pop_front();
  Vector6d d = -zero_;
  for (const Vector6d& t : recent_) d += t / static_cast<double>(recent_.size());
  r.shift_mm = normal_motion_mm(d, f.information, f.points);
  r.turn_deg = degrees_of(d);
  const Vector6d own = f.twist - zero_;
  r.frame_shift_mm = normal_motion_mm(own, f.information, f.points);
  r.frame_turn_deg = degrees_of(own);
  beyond_ = r.shift_mm > params_.moved_mm || r.turn_deg > params_.moved_deg ? beyond_ + 1 : 0;
  r.frames_beyond = beyond_;
  if (beyond_ > 0 || doubt_ > 0 || r.frame_shift_mm > params_.suspect_mm ||
      r.frame_turn_deg > params_.suspect_deg)
    r.state = AnchorState::suspect;
  doubt_ = std::max(0, doubt_ - 1);
  if (beyond_ >= params_.confirm_frames) {
    r.state = AnchorState::moved;
    reset();  // capture again at the new place, once settled
    settle_ = params_.recapture_after_frames;
  }
  return r;
}

}  // namespace tofnav::drf
