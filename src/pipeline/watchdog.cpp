#include "pipeline/watchdog.hpp"

#include <algorithm>

namespace tofnav::pipeline {

std::string_view to_string(Freshness freshness) {
  switch (freshness) {
    case Freshness::current:
      return "current";
    case Freshness::stale:
      return "stale";
    case Freshness::lost:
      return "lost";
  }
  return "lost";
}

Freshness freshness(double since_frame_ms, double period_ms, const WatchdogParams& params) {
  if (!(since_frame_ms == since_frame_ms)) return Freshness::lost;  // NaN: no frame at all
  if (since_frame_ms >= params.lost_ms) return Freshness::lost;
  const double stale_ms = std::max(params.stale_min_ms, params.stale_periods * period_ms);
  return since_frame_ms >= stale_ms ? Freshness::stale : Freshness::current;
}

}  // namespace tofnav::pipeline
