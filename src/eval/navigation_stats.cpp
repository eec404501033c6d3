#include "eval/navigation_stats.hpp"

#include <algorithm>
#include <cmath>

#include "nav/cup_angles.hpp"

namespace tofnav::eval {
namespace {

/// The pointer jobs' registration errors pooled into `s` (finished or not: the registration
/// is made before the navigation).
void pool_registration(const std::vector<std::pair<std::string, const NavigationFigures*>>& jobs,
                       NavigationStats& s) {
  double landmark_sq = 0, landmark_max = 0, tip_sq = 0;
  int landmark_jobs = 0, tip_jobs = 0;
  for (const auto& job : jobs) {
    const NavigationFigures& f = *job.second;
    if (f.landmark_rms_mm && f.landmark_max_mm) {
      landmark_sq += *f.landmark_rms_mm * *f.landmark_rms_mm, ++landmark_jobs;
      landmark_max = std::max(landmark_max, *f.landmark_max_mm);
    }
    if (f.tip_error_mm) tip_sq += *f.tip_error_mm * *f.tip_error_mm, ++tip_jobs;
  }
  if (landmark_jobs > 0) {
    s.landmark_rms_mm = std::sqrt(landmark_sq / landmark_jobs);
    s.landmark_max_mm = landmark_max;
  }
  if (tip_jobs > 0) s.tip_rms_mm = std::sqrt(tip_sq / tip_jobs);
}

}  // namespace

NavigationStats navigation_stats(
    const std::vector<std::pair<std::string, const NavigationFigures*>>& jobs) {
  NavigationStats s;
  s.jobs = static_cast<int>(jobs.size());
  std::vector<double> inclination, anteversion;
  double sq_inclination = 0, sq_anteversion = 0;
  int in_zone = 0;
  for (const auto& [id, f] : jobs) {
    s.false_current_frames += f->false_current_frames;
    if (!f->finished()) {
      s.unfinished.push_back(id + ": " + f->error);
      continue;
    }
    ++s.finished;
    inclination.push_back(f->inclination_error_deg());
    anteversion.push_back(f->anteversion_error_deg());
    s.max_abs_inclination_deg =
        std::max(s.max_abs_inclination_deg, std::abs(f->inclination_error_deg()));
    s.max_abs_anteversion_deg =
        std::max(s.max_abs_anteversion_deg, std::abs(f->anteversion_error_deg()));
    sq_inclination += f->rms_inclination_deg * f->rms_inclination_deg;
    sq_anteversion += f->rms_anteversion_deg * f->rms_anteversion_deg;
    s.max_inclination_deg = std::max(s.max_inclination_deg, f->max_inclination_deg);
    s.max_anteversion_deg = std::max(s.max_anteversion_deg, f->max_anteversion_deg);
    nav::CupAngles placed;
    placed.radiographic_inclination =
        nav::radians(f->target_inclination_deg - f->inclination_error_deg());
    placed.radiographic_anteversion =
        nav::radians(f->target_anteversion_deg - f->anteversion_error_deg());
    in_zone += nav::in_safe_zone(placed) ? 1 : 0;
  }
  s.inclination_deg = summarize(inclination);
  s.anteversion_deg = summarize(anteversion);
  if (s.finished > 0) {
    s.rms_inclination_deg = std::sqrt(sq_inclination / s.finished);
    s.rms_anteversion_deg = std::sqrt(sq_anteversion / s.finished);
  }
  if (s.jobs > 0) s.lewinnek_share = double(in_zone) / s.jobs;
  pool_registration(jobs, s);
  return s;
}

}  // namespace tofnav::eval
