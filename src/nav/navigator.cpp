#include "nav/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "geometry/rigid.hpp"

namespace tofnav::nav {
namespace {

constexpr double kFutureToleranceMs = 1.0;

std::string ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f ms", v);
  return buf;
}

void add(std::string& reasons, const std::string& r) {
  if (!reasons.empty()) reasons += "; ";
  reasons += r;
}

}  // namespace

std::string_view to_string(Validity validity) {
  switch (validity) {
    case Validity::current:
      return "current";
    case Validity::stale:
      return "stale";
    case Validity::unverified:
      return "unverified";
    case Validity::lost:
      return "lost";
    case Validity::none:
      return "none";
  }
  return "unknown";
}

std::optional<Validity> validity_from(std::string_view name) {
  for (Validity v :
       {Validity::current, Validity::stale, Validity::unverified, Validity::lost, Validity::none}) {
    if (to_string(v) == name) return v;
  }
  return std::nullopt;
}

CupNavigator::CupNavigator(const PelvicFrame& frame, const NavigationParams& params)
    : frame_(frame), params_(params) {
  if (!(params_.cup_axis_in_impactor.norm() > 1e-9) || !params_.cup_axis_in_impactor.allFinite()) {
    throw std::invalid_argument("CupNavigator: cup_axis_in_impactor must be a non-zero vector");
  }
  params_.cup_axis_in_impactor.normalize();
}

CupReading make_reading(const Eigen::Vector3d& axis_in_pelvis,
                        const Eigen::Vector3d& centre_in_pelvis, const NavigationParams& params) {
  CupReading r;
  r.axis_in_pelvis = axis_in_pelvis.normalized();
  r.centre_in_pelvis = centre_in_pelvis;
  r.angles = cup_angles(r.axis_in_pelvis);
  r.in_safe_zone = in_safe_zone(r.angles, params.zone);
  r.opens_laterally = opens_laterally(r.axis_in_pelvis, params.side);
  r.deviation = deviation_from(r.axis_in_pelvis, params.side, params.target);
  return r;
}

CupReading CupNavigator::reading_of(const Eigen::Isometry3d& impactor_to_reference) const {
  return make_reading(
      frame_.direction_in_pelvis(impactor_to_reference.linear() * params_.cup_axis_in_impactor),
      frame_.point_in_pelvis(impactor_to_reference.translation()), params_);
}

NavigationDisplay CupNavigator::update(const NavigationFrame& in) {
  NavigationDisplay d;
  d.frame_index = in.frame_index;
  d.t_ms = in.t_ms;
  d.impactor_status = in.impactor_status;
  d.reference_status = in.reference_status;

  bool lost = false, unverified = false, stale = false;
  std::string reasons;
  for (const auto& [name, status] :
       {std::pair{"impactor", in.impactor_status}, std::pair{"DRF", in.reference_status}}) {
    if (status == TrackStatus::lost) {
      lost = true;
      add(reasons, std::string(name) + " lost");
    } else if (status == TrackStatus::unverified) {
      unverified = true;
      add(reasons, std::string(name) + " pose unverified");
    }
  }
  if (!in.reference_doubt.empty()) {
    unverified = true;
    add(reasons, in.reference_doubt);
  }
  const bool both_tracking = !lost && !unverified;
  if (both_tracking) {
    if (const auto violation = geometry::rigid_violation(in.impactor_to_reference.matrix())) {
      unverified = true;
      add(reasons, "impactor_to_reference is not rigid: " + *violation);
    }
    for (const auto& [name, t] :
         {std::pair{"impactor", in.impactor_t_ms}, std::pair{"DRF", in.reference_t_ms}}) {
      const double age = in.t_ms - t;
      if (!std::isfinite(age)) {
        unverified = true;
        add(reasons, std::string(name) + " pose time is not finite");
      } else if (age < -kFutureToleranceMs) {
        unverified = true;
        add(reasons, std::string(name) + " pose is " + ms(-age) + " in the future");
      } else if (age > params_.max_age_ms) {
        stale = true;
        add(reasons,
            std::string(name) + " pose " + ms(age) + " old (max " + ms(params_.max_age_ms) + ")");
      }
    }
    const double skew = std::abs(in.impactor_t_ms - in.reference_t_ms);
    if (!unverified && skew > params_.max_skew_ms) {
      stale = true;
      add(reasons,
          "impactor and DRF poses " + ms(skew) + " apart (max " + ms(params_.max_skew_ms) + ")");
    }
    if (!unverified && skew <= params_.max_skew_ms) {
      CupReading r = reading_of(in.impactor_to_reference);
      r.frame_index = in.frame_index;
      r.t_ms = std::min(in.impactor_t_ms, in.reference_t_ms);
      d.measured = r;
      last_ = r;
    }
  }

  if (!lost && !unverified && !stale && d.measured) {
    d.validity = Validity::current;
  } else {
    d.validity = lost ? Validity::lost : unverified ? Validity::unverified : Validity::stale;
    d.reason = reasons;
  }
  if (last_) {
    d.reading = last_;
    d.age_ms = in.t_ms - last_->t_ms;
    if (d.validity != Validity::current) {
      d.reason += "; showing the reading of frame " + std::to_string(last_->frame_index) + ", " +
                  ms(d.age_ms) + " old";
    }
  } else if (d.validity != Validity::current) {
    d.reason += "; no reading yet";
  }
  return d;
}

}  // namespace tofnav::nav
