#include "eval/navigation_tables.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/json_text.hpp"
#include "eval/number_text.hpp"

namespace tofnav::eval {
namespace {

nlohmann::ordered_json error_object(const ErrorStats& s, double max_abs) {
  return {{"mean", rounded_number(s.mean)},
          {"sd", rounded_number(s.sd)},
          {"rms", rounded_number(s.rms)},
          {"max_abs", rounded_number(max_abs)}};
}

/// The CSV cell of an optional figure: empty when absent.
std::string optional_text(const std::optional<double>& v) {
  return v ? number_text(*v) : "";
}

nlohmann::ordered_json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(rounded_number(*v)) : nlohmann::ordered_json();
}

}  // namespace

std::vector<std::pair<std::string, const NavigationStats*>> navigation_rows(
    const ExperimentStats& e) {
  std::vector<std::pair<std::string, const NavigationStats*>> rows;
  for (const SettingStats& s : e.settings)
    if (s.navigation) rows.emplace_back(s.setting, &*s.navigation);
  if (e.navigation) rows.emplace_back("all", &*e.navigation);
  return rows;
}

std::string navigation_csv(const ExperimentStats& e) {
  std::string text =
      "setting,jobs,finished,"
      "final_inclination_mean_deg,final_inclination_sd_deg,final_inclination_rms_deg,"
      "final_inclination_max_abs_deg,"
      "final_anteversion_mean_deg,final_anteversion_sd_deg,final_anteversion_rms_deg,"
      "final_anteversion_max_abs_deg,"
      "navigation_inclination_rms_deg,navigation_inclination_max_deg,"
      "navigation_anteversion_rms_deg,navigation_anteversion_max_deg,"
      "false_current_frames,lewinnek_share,"
      "landmark_error_rms_mm,landmark_error_max_mm,tip_error_rms_mm\n";
  for (const auto& [setting, n] : navigation_rows(e)) {
    const ErrorStats& i = n->inclination_deg;
    const ErrorStats& a = n->anteversion_deg;
    text += csv_field(setting) + "," + std::to_string(n->jobs) + "," + std::to_string(n->finished) +
            "," + number_text(i.mean) + "," + number_text(i.sd) + "," + number_text(i.rms) + "," +
            number_text(n->max_abs_inclination_deg) + "," + number_text(a.mean) + "," +
            number_text(a.sd) + "," + number_text(a.rms) + "," +
            number_text(n->max_abs_anteversion_deg) + "," + number_text(n->rms_inclination_deg) +
            "," + number_text(n->max_inclination_deg) + "," + number_text(n->rms_anteversion_deg) +
            "," + number_text(n->max_anteversion_deg) + "," +
            std::to_string(n->false_current_frames) + "," + number_text(n->lewinnek_share) + "," +
            optional_text(n->landmark_rms_mm) + "," + optional_text(n->landmark_max_mm) + "," +
            optional_text(n->tip_rms_mm) + "\n";
  }
  return text;
}

std::string navigation_json_text(const ExperimentStats& e) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& [setting, n] : navigation_rows(e)) {
    rows.push_back({{"setting", setting},
                    {"jobs", n->jobs},
                    {"finished", n->finished},
                    {"final_error_deg",
                     {{"radiographic_inclination",
                       error_object(n->inclination_deg, n->max_abs_inclination_deg)},
                      {"radiographic_anteversion",
                       error_object(n->anteversion_deg, n->max_abs_anteversion_deg)}}},
                    {"navigation_error_deg",
                     {{"radiographic_inclination",
                       {{"rms", rounded_number(n->rms_inclination_deg)},
                        {"max", rounded_number(n->max_inclination_deg)}}},
                      {"radiographic_anteversion",
                       {{"rms", rounded_number(n->rms_anteversion_deg)},
                        {"max", rounded_number(n->max_anteversion_deg)}}}}},
                    {"false_current_frames", n->false_current_frames},
                    {"lewinnek_share", rounded_number(n->lewinnek_share)},
                    {"registration_error_mm",
                     {{"landmarks_rms", optional_number(n->landmark_rms_mm)},
                      {"landmarks_max", optional_number(n->landmark_max_mm)},
                      {"tip_rms", optional_number(n->tip_rms_mm)}}}});
  }
  const nlohmann::ordered_json j = {
      {"experiment", e.name}, {"description", e.description}, {"rows", std::move(rows)}};
  return json_text(j, 2) + "\n";
}

}  // namespace tofnav::eval
