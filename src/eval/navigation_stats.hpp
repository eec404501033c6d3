#pragma once
// The navigation jobs of a setting (or of a whole experiment) summarised: the final record's
// cup-angle errors (navigated - true, radiographic, degrees; mean = trueness, SD = precision,
// ISO 5725), the navigation phase's RMS pooled over the jobs, and the share of cups inside the
// Lewinnek zone (RI 40 +- 10, RA 15 +- 10 deg) when the surgeon turns the cup until the display
// reads the plan: the cup then truly sits at plan - error.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/stats.hpp"
#include "eval/navigation_figures.hpp"

namespace tofnav::eval {

struct NavigationStats {
  int jobs = 0, finished = 0;                   ///< jobs; jobs with a final record
  ErrorStats inclination_deg, anteversion_deg;  ///< signed final errors of the finished jobs
  double max_abs_inclination_deg = 0, max_abs_anteversion_deg = 0;  ///< max |final error|
  /// Navigation phase: sqrt(mean over the finished jobs of their RMS^2), and the largest max.
  double rms_inclination_deg = 0, rms_anteversion_deg = 0;
  double max_inclination_deg = 0, max_anteversion_deg = 0;
  int false_current_frames = 0;  ///< current readings with the impactor out of view, all jobs
  /// Finished jobs whose cup, aligned by the display to the plan, is inside the Lewinnek zone,
  /// over all jobs (an unfinished job counts as outside).
  double lewinnek_share = 0;
  /// Pointer jobs: the landmarks' distance from the truth, sqrt(mean over the jobs of their
  /// RMS^2) and the largest; the calibrated tip's RMS distance from the true tip (mm). Empty
  /// when no job digitised.
  std::optional<double> landmark_rms_mm, landmark_max_mm, tip_rms_mm;
  std::vector<std::string> unfinished;  ///< "JOB: why it made no final record"
};

/// The jobs' figures, each with its job id.
NavigationStats navigation_stats(
    const std::vector<std::pair<std::string, const NavigationFigures*>>& jobs);

}  // namespace tofnav::eval
