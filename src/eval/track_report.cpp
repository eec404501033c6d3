#include "eval/track_report.hpp"

namespace tofnav::eval {

nlohmann::ordered_json stats_json(const ErrorStats& s) {
  return {{"mean", s.mean}, {"sd", s.sd}, {"rms", s.rms}, {"p95", s.p95}, {"max", s.max}};
}

nlohmann::ordered_json track_report_json(const pose::EvaluationReport& rep, const TrackTally& tally,
                                         const std::vector<drf::MarkerGeometry>& tools,
                                         const std::string& reference) {
  nlohmann::ordered_json report = {
      {"frames", rep.frames},
      {"visible_frames", rep.visible_frames},
      {"recognition_rate", rep.recognition_rate},
      {"false_pose_rate", rep.false_pose_rate},
      {"axis_error_deg", stats_json(rep.axis_error_deg)},
      {"position_error_mm", stats_json(rep.position_error_mm)},
      {"ms_per_frame", {{"median", rep.ms_median}, {"p95", rep.ms_p95}}}};
  // The marker tools, the reference first: errors of the filtered pose over `tracking` frames.
  nlohmann::ordered_json tool_report = nlohmann::ordered_json::object();
  for (const drf::MarkerGeometry& g : tools) {
    const auto it = tally.tool_errors.find(g.name);
    if (it == tally.tool_errors.end()) continue;
    const ToolErrors& e = it->second;
    const ErrorStats rot = e.rotation_deg.stats(), trans = e.translation_mm.stats();
    tool_report[g.name] = {{"frames_with_truth", e.frames_with_truth},
                           {"tracking_frames", e.tracking},
                           {"rotation_error_deg", stats_json(rot)},
                           {"translation_error_mm", stats_json(trans)}};
    if (g.name != reference) continue;
    report["reference_rotation_error_deg"] = stats_json(rot);
    report["reference_translation_error_mm"] = stats_json(trans);
    report["reference_tracking_frames"] = e.tracking;
  }
  report["tools"] = std::move(tool_report);
  return report;
}

}  // namespace tofnav::eval
