#pragma once
// Live cup angles with the age and status of the poses behind them. Nothing stale or
// unverified is ever reported as current (DESIGN.md: stale angles in an operating room are a
// safety fault):
//  - a reading is computed only from an impactor pose and a DRF pose that are both `tracking`,
//    rigid, not from the future and no more than max_skew_ms apart;
//  - the display is `current` only when this frame produced such a reading and its age
//    (display time - capture time of the older pose) is at most max_age_ms;
//  - otherwise the display shows the last reading, marked stale / unverified / lost, with
//    its age and the reason.

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "core/track_status.hpp"
#include "nav/cup_angles.hpp"
#include "nav/pelvic_frame.hpp"

namespace tofnav::nav {

/// What the pipeline hands over per frame.
struct NavigationFrame {
  int frame_index = 0;
  double t_ms = 0.0;  ///< display time (the frame's capture time when replaying a recording)
  /// Impactor model -> reference (DRF); cup centre at the model origin, cup axis along
  /// NavigationParams::cup_axis_in_impactor (+Z).
  Eigen::Isometry3d impactor_to_reference = Eigen::Isometry3d::Identity();
  TrackStatus impactor_status = TrackStatus::lost;
  double impactor_t_ms = 0.0;  ///< capture time of the frame the impactor pose comes from
  TrackStatus reference_status = TrackStatus::lost;
  double reference_t_ms = 0.0;  ///< capture time of the frame the DRF pose comes from
  /// Non-empty: the DRF may have moved on the bone in this frame (why, for the surgeon); the
  /// frame's poses are then unverified and give no reading.
  std::string reference_doubt;
};

/// impactor_to_reference from the two camera poses the trackers give.
inline Eigen::Isometry3d compose_impactor_to_reference(
    const Eigen::Isometry3d& impactor_to_camera, const Eigen::Isometry3d& reference_to_camera) {
  return reference_to_camera.inverse() * impactor_to_camera;
}

struct NavigationParams {
  HipSide side = HipSide::right;
  double max_age_ms = 200.0;   ///< older readings are stale
  double max_skew_ms = 100.0;  ///< impactor and DRF poses further apart are not one reading
  /// The final record: the current readings of this long up to the last one (ms) that lie
  /// within `final_still_deg` of it (the cup held still, not the swing before), fitted with a
  /// straight line through time and read at the last one's time (0: the last reading alone).
  double final_window_ms = 1000.0;
  double final_still_deg = 1.0;
  Eigen::Vector3d cup_axis_in_impactor = Eigen::Vector3d::UnitZ();
  SafeZone zone;
  CupTarget target;
};

/// One cup measurement from a verified pose pair.
struct CupReading {
  int frame_index = 0;
  double t_ms = 0.0;  ///< capture time of the older of the two poses
  Eigen::Vector3d axis_in_pelvis = Eigen::Vector3d::Zero();    ///< unit, (R, A, S)
  Eigen::Vector3d centre_in_pelvis = Eigen::Vector3d::Zero();  ///< mm from the ASIS midpoint
  CupAngles angles;
  bool in_safe_zone = false;
  bool opens_laterally = true;  ///< false: axis points medially for the side (check side/ASIS)
  Deviation deviation;          ///< from NavigationParams::target
};

/// The reading of a cup axis and centre in pelvic coordinates under `params` (side, zone,
/// target); frame_index and t_ms are left 0.
CupReading make_reading(const Eigen::Vector3d& axis_in_pelvis,
                        const Eigen::Vector3d& centre_in_pelvis, const NavigationParams& params);

enum class Validity { current, stale, unverified, lost, none };
std::string_view to_string(Validity validity);
std::optional<Validity> validity_from(std::string_view name);

struct NavigationDisplay {
  int frame_index = 0;
  double t_ms = 0.0;
  Validity validity = Validity::none;
  std::string reason;                 ///< empty when current
  std::optional<CupReading> reading;  ///< this frame's when current, else the last one
  double age_ms = 0.0;                ///< t_ms - reading->t_ms (0 without a reading)
  TrackStatus impactor_status = TrackStatus::lost;   ///< this frame's
  TrackStatus reference_status = TrackStatus::lost;  ///< this frame's
  /// This frame's measurement when the poses were verified, even if too old to be current.
  std::optional<CupReading> measured;
  bool is_current() const { return validity == Validity::current; }
};

class CupNavigator {
 public:
  CupNavigator(const PelvicFrame& frame, const NavigationParams& params);

  NavigationDisplay update(const NavigationFrame& input);

  /// The most recent reading from verified poses (what a non-current display shows).
  const std::optional<CupReading>& last_reading() const { return last_; }
  /// For a resumed session: the reading to show (as stale) until a new one arrives.
  void restore_last_reading(const CupReading& reading) { last_ = reading; }
  const NavigationParams& params() const { return params_; }
  const PelvicFrame& frame() const { return frame_; }

  /// The reading of a pose on its own (no time or status checks).
  CupReading reading_of(const Eigen::Isometry3d& impactor_to_reference) const;

 private:
  PelvicFrame frame_;
  NavigationParams params_;
  std::optional<CupReading> last_;
};

}  // namespace tofnav::nav
