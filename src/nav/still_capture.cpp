#include "nav/still_capture.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tofnav::nav {
namespace {

template <class It>
std::pair<Eigen::Vector3d, double> mean_and_spread(It first, It last) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (It it = first; it != last; ++it, ++n) mean += it->tip;
  mean /= std::max(n, 1);
  double spread = 0.0;
  for (It it = first; it != last; ++it) spread = std::max(spread, (it->tip - mean).norm());
  return {mean, spread};
}

/// The spread limit of a window: max_spread, or what the samples' measurement noise explains.
template <class It>
double spread_limit(It first, It last, double max_spread) {
  double sum = 0.0;
  int n = 0;
  for (It it = first; it != last; ++it, ++n) sum += it->variance;
  if (n == 0 || sum <= 0.0) return max_spread;
  constexpr double chi2_3dof_999 = 16.27;
  return std::max(max_spread, std::sqrt(chi2_3dof_999 * sum / n / 3.0));
}

bool usable(const TipSample& s) {
  return s.status == TrackStatus::tracking && s.tip.allFinite() && std::isfinite(s.t_ms);
}

std::string format(const char* pattern, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, pattern, a, b);
  return buf;
}

}  // namespace

StillPeriod StillnessDetector::summarize() const {
  StillPeriod p;
  const auto [mean, spread] = mean_and_spread(window_.begin(), window_.end());
  p.point = mean;
  p.spread = spread;
  double sum = 0.0;
  for (const TipSample& s : window_) sum += (s.tip - mean).squaredNorm();
  p.samples = static_cast<int>(window_.size());
  p.rms = std::sqrt(sum / std::max<std::size_t>(window_.size(), 1));
  p.t_start_ms = window_.front().t_ms;
  p.t_end_ms = window_.back().t_ms;
  return p;
}

StillProgress StillnessDetector::add(const TipSample& sample) {
  StillProgress progress;
  if (!usable(sample)) {
    window_.clear();
    progress.state = StillState::not_tracked;
    return progress;
  }
  if (!window_.empty() && (sample.t_ms - window_.back().t_ms > params_.max_gap_ms ||
                           sample.t_ms < window_.back().t_ms)) {
    window_.clear();
  }
  window_.push_back(sample);
  bool trimmed = false;
  while (window_.size() > 1 &&
         mean_and_spread(window_.begin(), window_.end()).second >
             spread_limit(window_.begin(), window_.end(), params_.max_spread)) {
    window_.pop_front();
    trimmed = true;
  }
  const StillPeriod now = summarize();
  progress.still_ms = now.duration_ms();
  progress.spread = now.spread;
  if (now.duration_ms() >= params_.min_duration_ms && now.samples >= params_.min_samples) {
    progress.state = StillState::still;
    progress.period = now;
  } else {
    progress.state = trimmed || window_.size() == 1 ? StillState::moving : StillState::settling;
  }
  return progress;
}

Result<StillPeriod> find_still_period(std::span<const TipSample> samples,
                                      const StillParams& params) {
  StillnessDetector detector(params);
  for (const TipSample& s : samples) {
    StillProgress p = detector.add(s);
    if (p.period) return *p.period;
  }
  if (samples.empty()) return fail("landmark: no pointer samples");
  const auto tracked = std::count_if(samples.begin(), samples.end(), usable);
  const double tracked_share = static_cast<double>(tracked) / static_cast<double>(samples.size());
  // Longest tracked stretch, and the smallest spread over any stretch of min_duration_ms.
  double longest = 0.0, best_spread = std::numeric_limits<double>::infinity();
  std::size_t start = 0;
  for (std::size_t i = 0; i <= samples.size(); ++i) {
    const bool breaks = i == samples.size() || !usable(samples[i]) ||
                        (i > start && samples[i].t_ms - samples[i - 1].t_ms > params.max_gap_ms);
    if (!breaks) continue;
    if (i > start) {
      longest = std::max(longest, samples[i - 1].t_ms - samples[start].t_ms);
      std::size_t j = start;
      for (std::size_t k = start; k < i; ++k) {
        while (j < i && samples[j].t_ms - samples[k].t_ms < params.min_duration_ms) ++j;
        if (j == i) break;
        best_spread =
            std::min(best_spread, mean_and_spread(samples.begin() + static_cast<long>(k),
                                                  samples.begin() + static_cast<long>(j) + 1)
                                      .second);
      }
    }
    start = i + 1;
  }
  if (tracked_share < 0.5) {
    return fail(
        format("landmark: pointer tracked in only %.0f %% of the samples", 100.0 * tracked_share));
  }
  if (longest < params.min_duration_ms) {
    return fail(format("landmark: pointer tracked for at most %.0f ms at a time (need %.0f ms)",
                       longest, params.min_duration_ms));
  }
  return fail(
      format("landmark: pointer moved: the smallest tip spread over any still window was "
             "%.1f mm (max %.1f mm); hold the pointer still on the landmark",
             best_spread, params.max_spread));
}

LandmarkAcquisition::LandmarkAcquisition(AcquisitionParams params)
    : params_(params), detector_(params.still) {
  order_ = {Landmark::asis_right, Landmark::asis_left};
  if (params_.use_symphysis) {
    order_.push_back(Landmark::symphysis);
  } else {
    order_.push_back(Landmark::pubic_tubercle_right);
    order_.push_back(Landmark::pubic_tubercle_left);
  }
}

std::optional<Landmark> LandmarkAcquisition::current() const {
  for (Landmark l : order_) {
    const bool done = std::any_of(captured_.begin(), captured_.end(),
                                  [l](const CapturedLandmark& c) { return c.landmark == l; });
    if (!done) return l;
  }
  return std::nullopt;
}

LandmarkAcquisition::Step LandmarkAcquisition::add(const TipSample& sample) {
  Step step;
  step.landmark = current();
  if (!step.landmark) return step;
  if (last_capture_) {
    if (usable(sample) && (sample.tip - *last_capture_).norm() < params_.rearm_distance) {
      step.waiting_for_move = true;
      step.progress.state = StillState::moving;
      return step;
    }
    if (usable(sample)) last_capture_.reset();
  }
  step.progress = detector_.add(sample);
  if (step.progress.period) {
    CapturedLandmark c{*step.landmark, *step.progress.period};
    captured_.push_back(c);
    step.captured = c;
    last_capture_ = c.period.point;
    detector_.reset();
  }
  return step;
}

void LandmarkAcquisition::redo(Landmark landmark) {
  std::erase_if(captured_,
                [landmark](const CapturedLandmark& c) { return c.landmark == landmark; });
  detector_.reset();
}

PelvicLandmarks LandmarkAcquisition::landmarks() const {
  PelvicLandmarks out;
  for (const CapturedLandmark& c : captured_) out.set(c.landmark, c.period.point);
  return out;
}

}  // namespace tofnav::nav
