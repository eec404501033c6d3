#include "eval/tables.hpp"
#include "core/json_text.hpp"
#include "eval/navigation_tables.hpp"
#include "eval/number_text.hpp"
#include "eval/real_tables.hpp"
#include "sensor/file_util.hpp"

#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

std::string stats_cells(const ErrorStats& s) {
  return number_text(s.mean) + "," + number_text(s.sd) + "," + number_text(s.rms) + "," +
         number_text(s.p95) + "," + number_text(s.max);
}

nlohmann::ordered_json stats_object(const ErrorStats& s) {
  // Through the same text as the CSV, so that both say the same digits.
  return {{"count", s.count},
          {"mean", rounded_number(s.mean)},
          {"sd", rounded_number(s.sd)},
          {"rms", rounded_number(s.rms)},
          {"p95", rounded_number(s.p95)},
          {"max", rounded_number(s.max)}};
}

}  // namespace

std::string stats_csv(const ExperimentStats& e) {
  std::string text =
      "setting,x,jobs,frames,visible_frames,verified,recognition_rate,false_pose_rate,"
      "axis_mean_deg,axis_sd_deg,axis_rms_deg,axis_p95_deg,axis_max_deg,"
      "centre_mean_mm,centre_sd_mm,centre_rms_mm,centre_p95_mm,centre_max_mm,"
      "ms_median,ms_p95\n";
  for (const SettingStats& s : e.settings) {
    text += csv_field(s.setting) + "," + number_text(s.x) + "," + std::to_string(s.jobs) + "," +
            std::to_string(s.frames) + "," + std::to_string(s.visible_frames) + "," +
            std::to_string(s.verified) + "," + number_text(s.recognition_rate) + "," +
            number_text(s.false_pose_rate) + "," + stats_cells(s.axis_deg) + "," +
            stats_cells(s.centre_mm) + "," + number_text(s.ms_median) + "," +
            number_text(s.ms_p95) + "\n";
  }
  return text;
}

std::string stats_json_text(const ExperimentStats& e) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const SettingStats& s : e.settings) {
    rows.push_back({{"setting", s.setting},
                    {"x", s.x},
                    {"jobs", s.jobs},
                    {"frames", s.frames},
                    {"visible_frames", s.visible_frames},
                    {"verified", s.verified},
                    {"recognition_rate", rounded_number(s.recognition_rate)},
                    {"false_pose_rate", rounded_number(s.false_pose_rate)},
                    {"axis_error_deg", stats_object(s.axis_deg)},
                    {"centre_error_mm", stats_object(s.centre_mm)},
                    {"ms_per_frame", {{"median", s.ms_median}, {"p95", s.ms_p95}}}});
  }
  const nlohmann::ordered_json j = {{"experiment", e.name},
                                    {"description", e.description},
                                    {"x_label", e.x_label},
                                    {"settings", std::move(rows)}};
  return json_text(j, 2) + "\n";
}

Status write_tables(const std::vector<ExperimentStats>& stats, const fs::path& out) {
  for (const ExperimentStats& e : stats) {
    const bool real = is_real_experiment(e);  // its table is per dataset and measure
    const std::string csv = real ? real_csv(e) : stats_csv(e);
    const std::string json = real ? real_json_text(e) : stats_json_text(e);
    if (Status s = sensor::write_file_atomic(out / (e.name + ".csv"), csv); !s) return s;
    if (Status s = sensor::write_file_atomic(out / (e.name + ".json"), json); !s) return s;
    if (!e.navigation) continue;
    const fs::path stem = out / (e.name + "-navigation");
    if (Status s = sensor::write_file_atomic(stem.string() + ".csv", navigation_csv(e)); !s)
      return s;
    if (Status s = sensor::write_file_atomic(stem.string() + ".json", navigation_json_text(e)); !s)
      return s;
  }
  return ok_status();
}

}  // namespace tofnav::eval
