#pragma once
// The freshness of what a live display shows: when no frame has arrived for a while, every
// value is stale, and after longer lost (issue 19: 3 frame periods but at least 150 ms; 500 ms).

#include <string_view>

namespace tofnav::pipeline {

struct WatchdogParams {
  double stale_periods = 3;   ///< frame periods without a frame before values are stale
  double stale_min_ms = 150;  ///< ... but at least this long, ms
  double lost_ms = 500;       ///< without a frame this long, values are lost, ms
};

enum class Freshness { current, stale, lost };
std::string_view to_string(Freshness freshness);

/// `since_frame_ms`: time since the last frame arrived; `period_ms`: the source's frame period.
Freshness freshness(double since_frame_ms, double period_ms, const WatchdogParams& params = {});

}  // namespace tofnav::pipeline
