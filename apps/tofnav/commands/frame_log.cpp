#include "commands/frame_log.hpp"

#include <string>

#include <spdlog/spdlog.h>

namespace tofnav::app {

void log_frame_stages(const pipeline::FrameResult& r) {
  if (!spdlog::default_logger_raw()->should_log(spdlog::level::debug)) return;
  std::string tools;
  for (const pipeline::ToolPose& t : r.tools) {
    tools += fmt::format(" {} {} ({} markers)", t.name, to_string(t.status), t.markers_used);
  }
  std::string instrument = "none";
  if (r.has_instrument) {
    const pose::PoseResult& p = r.instrument;
    instrument = fmt::format("{} score {:.2f}{}{}{}", to_string(p.status), p.score,
                             p.rejected.empty() ? "" : " rejected: ", p.rejected,
                             p.redetected ? ", detected" : "");
  }
  const pipeline::StageTimes& t = r.times;
  spdlog::debug(
      "frame {} {:.1f} ms: reference {} (FRE {:.2f} mm); tools:{}; impactor {}; {} points; "
      "stages cloud {:.1f} drf {:.1f} background {:.1f} pose {:.1f} total {:.1f} ms",
      r.index, r.t_ms, to_string(r.reference_status), r.reference_fre_mm, tools, instrument,
      r.valid_points, t.cloud_ms, t.drf_ms, t.background_ms, t.pose_ms, t.total_ms);
}

}  // namespace tofnav::app
