#include "nav/workflow.hpp"

#include <array>
#include <cstdio>
#include <vector>

namespace tofnav::nav {
namespace {

constexpr std::array<std::pair<Phase, std::string_view>, 6> kPhases{{
    {Phase::setup, "setup"},
    {Phase::tool_check, "tool_check"},
    {Phase::pelvic_registration, "pelvic_registration"},
    {Phase::navigation, "navigation"},
    {Phase::final_record, "final_record"},
    {Phase::report, "report"},
}};

}  // namespace

std::string_view to_string(Phase phase) {
  for (const auto& [p, name] : kPhases) {
    if (p == phase) return name;
  }
  return "unknown";
}

std::optional<Phase> phase_from(std::string_view name) {
  for (const auto& [p, n] : kPhases) {
    if (n == name) return p;
  }
  return std::nullopt;
}

Status Workflow::require(Phase phase, std::string_view action) const {
  if (phase_ == phase) return ok_status();
  return fail("workflow: cannot " + std::string(action) + " in phase " +
              std::string(to_string(phase_)) + " (only in " + std::string(to_string(phase)) + ")");
}

Status Workflow::begin(const SessionSetup& setup) {
  if (Status s = require(Phase::setup, "set up the session"); !s) return s;
  if (!(setup.navigation.max_age_ms > 0.0) || !(setup.navigation.max_skew_ms >= 0.0)) {
    return fail("workflow: setup: max_age_ms must be > 0 and max_skew_ms >= 0");
  }
  if (!(setup.navigation.final_window_ms >= 0.0) || !(setup.navigation.final_still_deg > 0.0)) {
    return fail("workflow: setup: final_window_ms must be >= 0 and final_still_deg > 0");
  }
  if (!(setup.navigation.cup_axis_in_impactor.norm() > 1e-9)) {
    return fail("workflow: setup: cup_axis_in_impactor must be a non-zero vector");
  }
  setup_ = setup;
  phase_ = Phase::tool_check;
  return ok_status();
}

Status Workflow::check_tools(const ToolCheck& check) {
  if (Status s = require(Phase::tool_check, "check the tools"); !s) return s;
  std::string problems;
  auto add = [&problems](const std::string& p) { problems += problems.empty() ? p : "; " + p; };
  if (check.reference != TrackStatus::tracking) {
    add("the pelvic DRF is " + std::string(to_string(check.reference)));
  }
  if (check.impactor != TrackStatus::tracking) {
    add("the impactor is " + std::string(to_string(check.impactor)));
  }
  if (setup_.use_pointer) {
    if (!check.pointer || *check.pointer != TrackStatus::tracking) {
      add("the pointer is " +
          std::string(check.pointer ? to_string(*check.pointer) : std::string_view("not seen")));
    }
    if (!check.pivot) {
      add("the pointer tip is not calibrated (pivot calibration missing)");
    } else if (const std::string why = pivot_rejection(*check.pivot, setup_.max_pivot_rms);
               !why.empty()) {
      add(why);
    }
  }
  if (!problems.empty()) return fail("tool check: " + problems);
  tools_ = check;
  phase_ = Phase::pelvic_registration;
  return ok_status();
}

Status Workflow::register_pelvis(const Registration& registration) {
  if (Status s = require(Phase::pelvic_registration, "register the pelvis"); !s) return s;
  if (!registration.valid()) {
    std::string errors;
    for (const Finding& f : registration.check.findings) {
      if (f.severity != Severity::error) continue;
      errors += errors.empty() ? f.message : "; " + f.message;
    }
    return fail("registration rejected: " + errors);
  }
  registration_ = registration;
  return ok_status();
}

Status Workflow::start_navigation() {
  if (Status s = require(Phase::pelvic_registration, "start navigation"); !s) return s;
  if (!registration_ || !registration_->valid()) {
    return fail("workflow: navigation needs a valid pelvic registration first");
  }
  navigator_.emplace(registration_->frame, setup_.navigation);
  last_display_.reset();
  phase_ = Phase::navigation;
  return ok_status();
}

NavigationDisplay Workflow::navigate(const NavigationFrame& frame) {
  if (phase_ != Phase::navigation || !navigator_) {
    NavigationDisplay d;
    d.frame_index = frame.frame_index;
    d.t_ms = frame.t_ms;
    d.impactor_status = frame.impactor_status;
    d.reference_status = frame.reference_status;
    d.reason = "not navigating (phase " + std::string(to_string(phase_)) + ")";
    return d;
  }
  NavigationDisplay d = navigator_->update(frame);
  last_display_ = d;
  if (d.is_current() && d.reading &&
      (recent_current_.empty() || recent_current_.back().frame_index != d.reading->frame_index)) {
    recent_current_.push_back(*d.reading);
    const double window = setup_.navigation.final_window_ms;
    while (recent_current_.front().t_ms < d.reading->t_ms - window) recent_current_.pop_front();
  }
  return d;
}

namespace {

// The held cup at the last reading's time: a straight line through time fitted to the
// readings within `still_deg` of the last one (each axis and centre component), read at the
// last reading's time. Averages the frames' noise and does not lag a cup still drifting.
CupReading held_reading(const std::deque<CupReading>& recent, const CupReading& last,
                        const NavigationParams& params) {
  const double still = std::cos(params.final_still_deg * M_PI / 180.0);
  std::vector<const CupReading*> held;
  for (const CupReading& r : recent) {
    if (r.t_ms < last.t_ms - params.final_window_ms || r.t_ms > last.t_ms) continue;
    if (r.axis_in_pelvis.dot(last.axis_in_pelvis) >= still) held.push_back(&r);
  }
  if (held.size() < 2) return last;
  double mean_t = 0;
  Eigen::Matrix<double, 6, 1> mean_x = Eigen::Matrix<double, 6, 1>::Zero();
  const auto x_of = [](const CupReading& r) {
    Eigen::Matrix<double, 6, 1> x;
    x << r.axis_in_pelvis, r.centre_in_pelvis;
    return x;
  };
  for (const CupReading* r : held) mean_t += r->t_ms - last.t_ms, mean_x += x_of(*r);
  const double n = static_cast<double>(held.size());
  mean_t /= n;
  mean_x /= n;
  double var_t = 0;
  Eigen::Matrix<double, 6, 1> cov = Eigen::Matrix<double, 6, 1>::Zero();
  for (const CupReading* r : held) {
    const double dt = r->t_ms - last.t_ms - mean_t;
    var_t += dt * dt;
    cov += dt * (x_of(*r) - mean_x);
  }
  // At the last reading's time (0): the mean moved along the fitted slope.
  const Eigen::Matrix<double, 6, 1> at_last =
      var_t > 1e-9 ? Eigen::Matrix<double, 6, 1>(mean_x - (cov / var_t) * mean_t) : mean_x;
  const Eigen::Vector3d axis = at_last.head<3>();
  if (!(axis.norm() > 0)) return last;
  CupReading out = make_reading(axis.normalized(), at_last.tail<3>(), params);
  out.frame_index = last.frame_index;
  out.t_ms = last.t_ms;
  return out;
}

}  // namespace

Result<FinalRecord> Workflow::record_final() {
  if (Status s = require(Phase::navigation, "record the final cup position"); !s) {
    return s.take_error();
  }
  if (!last_display_ || !last_display_->reading) {
    return fail("final record: no cup reading yet");
  }
  if (!last_display_->is_current()) {
    return fail("final record: the cup reading is not current (" + last_display_->reason +
                "): hold the impactor in view and record again");
  }
  const CupReading held = held_reading(recent_current_, *last_display_->reading, setup_.navigation);
  final_ = FinalRecord{held, last_display_->t_ms};
  phase_ = Phase::final_record;
  return *final_;
}

Status Workflow::reopen_navigation() {
  if (Status s = require(Phase::final_record, "reopen navigation"); !s) return s;
  final_.reset();
  phase_ = Phase::navigation;
  return ok_status();
}

Status Workflow::reregister() {
  if (Status s = require(Phase::navigation, "register again"); !s) return s;
  registration_.reset();
  navigator_.reset();
  last_display_.reset();
  recent_current_.clear();
  phase_ = Phase::pelvic_registration;
  return ok_status();
}

Status Workflow::report_written() {
  if (Status s = require(Phase::final_record, "close with a report"); !s) return s;
  phase_ = Phase::report;
  return ok_status();
}

Status Workflow::restore_final(const FinalRecord& record) {
  if (Status s = require(Phase::navigation, "restore the final record"); !s) return s;
  final_ = record;
  phase_ = Phase::final_record;
  return ok_status();
}

void Workflow::restore_last_reading(const CupReading& reading) {
  if (navigator_) navigator_->restore_last_reading(reading);
}

}  // namespace tofnav::nav
