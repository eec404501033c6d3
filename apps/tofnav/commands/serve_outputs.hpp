#pragma once
// What `tofnav serve` sends for one frame: the browser view's state (JSON), the OpenIGTLink
// messages (transforms in PLUS's names, the CupAngles string) and the image with its overlay.

#include <array>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "net/igtl_server.hpp"
#include "pipeline/navigation_run.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/watchdog.hpp"

namespace tofnav::app {

/// Frame-to-message latencies in 0.1 ms bins up to 2 s (flat memory over any run length).
class LatencyHistogram {
 public:
  void add(double ms);
  double quantile(double q) const;  ///< 0 when empty
  long count() const { return count_; }

 private:
  static constexpr int kBins = 20000;
  std::array<long, kBins + 1> bins_{};
  long count_ = 0;
};

/// Where one frame's latency went, ms: the pipeline, the workflow (journal commit included)
/// up to its report, and making and publishing the messages.
struct FrameStages {
  double process_ms = 0, workflow_ms = 0, publish_ms = 0;
};

/// One frame's latencies from its delivery by the source, ms: to its OpenIGTLink messages
/// (sent before the journal commit in navigation), to its browser state (after it).
struct FrameLatency {
  double igtl_ms = 0, state_ms = 0;
  FrameStages stages;
};

/// Frames, drops and latencies of a serve run; thread-safe.
class ServeStats {
 public:
  void frame(const FrameLatency& latency, int dropped_before, double t_wall_ms);
  /// fps, latency_ms {p50, p99, max} (to the OpenIGTLink messages), state_latency_ms {p50,
  /// p99, max} (to the browser state), stages_ms {process, workflow, publish: {p50, p99}},
  /// frames_processed, frames_dropped
  nlohmann::json json() const;
  long processed() const;
  long dropped() const;

 private:
  mutable std::mutex mutex_;
  LatencyHistogram all_, state_, process_, workflow_, publish_;
  long processed_ = 0, dropped_ = 0;
  double max_ms_ = 0, state_max_ms_ = 0;
  std::vector<double> recent_wall_ms_;  ///< the last frames' processing times, for fps
};

/// The messages of one processed frame, in PLUS's transform names (translation in mm; the
/// tracker is the ToF camera): only valid transforms are sent.
net::IgtlFrame igtl_frame(const pipeline::NavigationFrameReport& f,
                          const pipeline::NavigationRun& run, const std::string& reference,
                          const std::string& pointer, double capture_unix_ms,
                          const std::string& cup_angles_text);

/// The CupAngles STRING's JSON: index, t_ms, the six angles (null without a reading),
/// validity, age_ms, phase, next_step.
nlohmann::json cup_angles_message(const nlohmann::json& state, double age_ms);

/// Pixel positions (depth image) of the impactor's model points and the marker tools'
/// markers in this frame, for the browser view's overlay.
nlohmann::json frame_overlay(const pipeline::FrameResult& r, const pipeline::PipelineConfig& config,
                             const camera::PinholeCamera& depth_camera);

/// The frame's amplitude (else depth) as 8-bit grey for the view; empty when it has neither.
std::vector<std::uint8_t> view_image(const sensor::Frame& frame, int& width, int& height);

/// The state of a frame turned stale or lost by the watchdog (no frame for `since_ms`).
nlohmann::json watchdog_state(nlohmann::json last, pipeline::Freshness freshness, double since_ms,
                              const std::string& source_state);

}  // namespace tofnav::app
