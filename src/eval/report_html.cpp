#include "eval/report_html.hpp"
#include "core/html_text.hpp"
#include "eval/navigation_tables.hpp"
#include "eval/real_tables.hpp"

#include <cstdio>
#include <fstream>

namespace tofnav::eval {
namespace {

std::string esc(const std::string& s) {
  return html_escape(s);
}

std::string fmt(double v, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

std::string cells(const ErrorStats& s) {
  return "<td>" + fmt(s.mean, 3) + "</td><td>" + fmt(s.sd, 3) + "</td><td>" + fmt(s.rms, 3) +
         "</td><td>" + fmt(s.p95, 3) + "</td><td>" + fmt(s.max, 3) + "</td>";
}

std::string table(const ExperimentStats& e) {
  std::string t =
      "<table><tr><th rowspan=2>setting</th><th rowspan=2>jobs</th><th rowspan=2>frames</th>"
      "<th rowspan=2>recognition</th><th rowspan=2>false poses</th>"
      "<th colspan=5>cup axis error (deg)</th><th colspan=5>cup centre error (mm)</th>"
      "<th rowspan=2>ms/frame (median)</th></tr><tr>";
  for (int k = 0; k < 2; ++k) t += "<th>mean</th><th>SD</th><th>RMS</th><th>p95</th><th>max</th>";
  t += "</tr>\n";
  for (const SettingStats& s : e.settings) {
    t += "<tr><td>" + esc(s.setting) + "</td><td>" + std::to_string(s.jobs) + "</td><td>" +
         std::to_string(s.frames) + "</td><td>" + fmt(s.recognition_rate, 3) + "</td><td>" +
         fmt(s.false_pose_rate, 3) + "</td>" + cells(s.axis_deg) + cells(s.centre_mm) + "<td>" +
         fmt(s.ms_median, 1) + "</td></tr>\n";
  }
  return t + "</table>\n";
}

/// The pointer jobs' registration errors per setting (none: empty).
std::string registration_table(const ExperimentStats& e) {
  if (!e.navigation || !e.navigation->landmark_rms_mm) return "";
  std::string t =
      "<p>Registration by the pointer: the digitised landmarks' distance from the scene's "
      "(DRF frame) and the pivot-calibrated tip's distance from the pointer's true tip.</p>\n"
      "<table><tr><th>setting</th><th>landmarks RMS (mm)</th><th>landmarks max (mm)</th>"
      "<th>tip RMS (mm)</th></tr>\n";
  const auto mm = [](const std::optional<double>& v) {
    return v ? fmt(*v, 2) : std::string("&ndash;");
  };
  for (const auto& [setting, n] : navigation_rows(e))
    t += "<tr><td>" + esc(setting) + "</td><td>" + mm(n->landmark_rms_mm) + "</td><td>" +
         mm(n->landmark_max_mm) + "</td><td>" + mm(n->tip_rms_mm) + "</td></tr>\n";
  return t + "</table>\n";
}

std::string navigation_table(const ExperimentStats& e) {
  const bool pointer = e.navigation && e.navigation->landmark_rms_mm;
  std::string t =
      std::string("<p>Navigated as <code>tofnav navigate") +
      (pointer ? "</code>, the pelvis registered by the pointer" : " --plan</code>") +
      ": the final record's cup angles "
      "against the simulator's truth (signed, navigated - true; mean = trueness, SD = "
      "precision), the navigation phase's error RMS, and the share of cups inside the Lewinnek "
      "zone (RI 40 &plusmn; 10, RA 15 &plusmn; 10 deg) when the display is aligned to the plan. "
      "Table: <a href=\"" +
      esc(e.name) + "-navigation.csv\">" + esc(e.name) +
      "-navigation.csv</a>.</p>\n<table><tr><th rowspan=2>setting</th><th rowspan=2>jobs</th>"
      "<th rowspan=2>final records</th><th colspan=4>final inclination error (deg)</th>"
      "<th colspan=4>final anteversion error (deg)</th><th colspan=2>navigation RMS (deg)</th>"
      "<th rowspan=2>false current readings</th><th rowspan=2>Lewinnek share</th></tr><tr>";
  for (int k = 0; k < 2; ++k) t += "<th>mean</th><th>SD</th><th>RMS</th><th>max |e|</th>";
  t += "<th>inclination</th><th>anteversion</th></tr>\n";
  for (const auto& [setting, n] : navigation_rows(e)) {
    const ErrorStats& i = n->inclination_deg;
    const ErrorStats& a = n->anteversion_deg;
    // No final record: no errors to show.
    const bool finished = n->finished > 0;
    const auto f3 = [finished](double v) { return finished ? fmt(v, 3) : std::string("&ndash;"); };
    t += "<tr><td>" + esc(setting) + "</td><td>" + std::to_string(n->jobs) + "</td><td>" +
         std::to_string(n->finished) + "</td><td>" + f3(i.mean) + "</td><td>" + f3(i.sd) +
         "</td><td>" + f3(i.rms) + "</td><td>" + f3(n->max_abs_inclination_deg) + "</td><td>" +
         f3(a.mean) + "</td><td>" + f3(a.sd) + "</td><td>" + f3(a.rms) + "</td><td>" +
         f3(n->max_abs_anteversion_deg) + "</td><td>" + f3(n->rms_inclination_deg) + "</td><td>" +
         f3(n->rms_anteversion_deg) + "</td><td>" + std::to_string(n->false_current_frames) +
         "</td><td>" + fmt(n->lewinnek_share, 3) + "</td></tr>\n";
  }
  t += "</table>\n";
  if (!e.navigation->unfinished.empty()) {
    t += "<p>Jobs without a final record (counted outside the zone):</p>\n<ul>\n";
    for (const std::string& u : e.navigation->unfinished) t += "<li>" + esc(u) + "</li>\n";
    t += "</ul>\n";
  }
  return t + registration_table(e);
}

std::string real_section(const ExperimentStats& e) {
  return "<h2 id=\"" + esc(e.name) + "\">" + esc(e.name) + "</h2>\n<p>" + esc(e.description) +
         ": each figure as tofnav measures it today beside its published reference, with the "
         "tolerance of the dataset's test (tables: <a href=\"" +
         esc(e.name) + ".csv\">" + esc(e.name) + ".csv</a>, <a href=\"" + esc(e.name) + ".json\">" +
         esc(e.name) + ".json</a>)</p>\n" + real_html(e);
}

std::string section(const ExperimentStats& e) {
  if (is_real_experiment(e)) return real_section(e);
  std::string s = "<h2 id=\"" + esc(e.name) + "\">" + esc(e.name) + "</h2>\n<p>" +
                  esc(e.description) + " (tables: <a href=\"" + esc(e.name) + ".csv\">" +
                  esc(e.name) + ".csv</a>, <a href=\"" + esc(e.name) + ".json\">" + esc(e.name) +
                  ".json</a>)</p>\n" + table(e);
  if (e.navigation) s += navigation_table(e);
  for (const char* kind : {"-axis", "-centre", "-recognition", "-navigation"}) {
    if (std::string(kind) == "-navigation" && !e.navigation) continue;
    s += "<img src=\"" + esc(e.name + kind) + ".svg\" alt=\"" + esc(e.name + kind) + "\">\n";
  }
  return s;
}

}  // namespace

std::string report_html(const std::vector<ExperimentStats>& stats,
                        const std::vector<Requirement>& requirements, const std::string& plan_id) {
  std::string h =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>tofnav eval</title>\n"
      "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{font-size:90%;border-"
      "collapse:"
      "collapse;margin:8px 0}td,th{border:1px solid #bbb;padding:2px "
      "6px;text-align:right}td:first-child{white-space:nowrap}"
      "img{width:49%}</style></head><body>\n<h1>tofnav eval</h1>\n<p>Plan " +
      esc(plan_id) +
      ". Trueness = mean, precision = SD (ISO 5725); errors over verified poses on frames where "
      "the impactor is visible; recognition = correct poses / visible frames; false poses = "
      "verified poses outside 5 deg / 10 mm / all verified poses.</p>\n<h2>Requirements "
      "(reference lines)</h2>\n<ul>\n";
  for (const Requirement& r : requirements)
    h += "<li>" + esc(r.name) + ": cup axis " + fmt(r.axis_deg, 1) + " deg, cup centre " +
         fmt(r.centre_mm, 1) + " mm (" + esc(r.source) + ")</li>\n";
  h += "</ul>\n";
  for (const ExperimentStats& e : stats) h += section(e);
  return h + "</body></html>\n";
}

Status write_report(const std::vector<ExperimentStats>& stats,
                    const std::vector<Requirement>& requirements, const std::string& plan_id,
                    const std::filesystem::path& out) {
  const std::filesystem::path p = out / "report.html";
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << report_html(stats, requirements, plan_id);
  f.close();
  if (!f) return fail(p.string() + ": cannot write");
  return ok_status();
}

}  // namespace tofnav::eval
