#pragma once
// Landmark digitisation with a tracked pointer: the tip must rest still for a minimum time;
// the landmark is the mean tip position over that still period.
//
// Stillness: over a sliding window of consecutive tracked samples (no gap > max_gap_ms), every
// tip position lies within max_spread of the window mean; the window must last min_duration_ms
// with at least min_samples. A sample that is not `tracking` restarts the window. A still tip
// measured with noise scatters by that noise: the spread limit grows to what the samples'
// measurement variance explains (a sensor's noise is not motion).

#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/result.hpp"
#include "core/track_status.hpp"
#include "nav/pelvic_frame.hpp"

namespace tofnav::nav {

/// The pointer tip in reference (DRF) coordinates at one time.
struct TipSample {
  double t_ms = 0.0;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  TrackStatus status = TrackStatus::tracking;
  /// Measurement variance of `tip` (mm^2, trace of its covariance; nav::tip_variance); 0 when
  /// unknown.
  double variance = 0.0;
};

struct StillParams {
  double min_duration_ms = 1000.0;
  /// mm, largest distance of a tip position from the window mean; samples with a measurement
  /// variance may scatter further by what that noise explains: each within the 99.9 %
  /// chi-square (3 dof) radius sqrt(16.27 variance / 3) of the mean variance of the window.
  double max_spread = 1.0;
  double max_gap_ms = 200.0;  ///< a longer gap between samples restarts the window
  int min_samples = 10;
};

struct StillPeriod {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< mean tip position, mm
  double spread = 0.0;                              ///< largest distance from the mean, mm
  double rms = 0.0;                                 ///< RMS distance from the mean, mm
  int samples = 0;
  double t_start_ms = 0.0, t_end_ms = 0.0;
  double duration_ms() const { return t_end_ms - t_start_ms; }
};

enum class StillState { not_tracked, moving, settling, still };

struct StillProgress {
  StillState state = StillState::moving;
  double still_ms = 0.0;              ///< duration of the current still window
  double spread = 0.0;                ///< of the current window, mm
  std::optional<StillPeriod> period;  ///< set when state == still
};

class StillnessDetector {
 public:
  explicit StillnessDetector(StillParams params = {}) : params_(params) {}
  StillProgress add(const TipSample& sample);
  void reset() { window_.clear(); }
  const StillParams& params() const { return params_; }

 private:
  StillPeriod summarize() const;
  StillParams params_;
  std::deque<TipSample> window_;
};

/// Batch form: the first still period in `samples`, or why there is none ("pointer moved:
/// smallest spread over 1000 ms was 3.2 mm (max 1.0 mm)", "pointer tracked in 40 % of samples").
Result<StillPeriod> find_still_period(std::span<const TipSample> samples,
                                      const StillParams& params = {});

struct CapturedLandmark {
  Landmark landmark = Landmark::asis_right;
  StillPeriod period;
};

struct AcquisitionParams {
  StillParams still;
  /// After a capture the tip must move this far from the captured point before the next
  /// landmark can be captured (so one resting position never yields two landmarks).
  double rearm_distance = 20.0;
  /// Digitise the symphysis instead of both pubic tubercles.
  bool use_symphysis = false;
};

/// Guides the sequence right ASIS, left ASIS, right pubic tubercle, left pubic tubercle (or the
/// symphysis), feeding tip samples through a StillnessDetector.
class LandmarkAcquisition {
 public:
  explicit LandmarkAcquisition(AcquisitionParams params = {});

  struct Step {
    std::optional<Landmark> landmark;  ///< being digitised; empty when complete
    StillProgress progress;
    bool waiting_for_move = false;             ///< tip still near the previous capture
    std::optional<CapturedLandmark> captured;  ///< set on the sample that completed a capture
  };

  Step add(const TipSample& sample);
  /// Forgets `landmark` (and nothing else) so it is digitised again next.
  void redo(Landmark landmark);
  std::optional<Landmark> current() const;
  bool complete() const { return !current().has_value(); }
  const std::vector<CapturedLandmark>& captured() const { return captured_; }
  /// The captured landmarks (only meaningful when complete()).
  PelvicLandmarks landmarks() const;
  const std::vector<Landmark>& order() const { return order_; }

 private:
  AcquisitionParams params_;
  std::vector<Landmark> order_;
  std::vector<CapturedLandmark> captured_;
  StillnessDetector detector_;
  std::optional<Eigen::Vector3d> last_capture_;
};

}  // namespace tofnav::nav
