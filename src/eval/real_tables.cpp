#include "eval/real_tables.hpp"

#include <nlohmann/json.hpp>

#include "core/html_text.hpp"
#include "core/json_text.hpp"
#include "eval/number_text.hpp"

namespace tofnav::eval {
namespace {

std::string measure_row(const RealFigures& f, const RealMeasure& m) {
  return csv_field(f.dataset) + "," + csv_field(m.measure) + "," + csv_field(m.unit) + "," +
         number_text(m.measured) + "," + number_text(m.reference) + "," +
         number_text(m.difference()) + "," + to_string(m.rule) + "," + number_text(m.tolerance) +
         "," + (m.within() ? "true" : "false") + "," + csv_field(m.source) + "," +
         csv_field(f.path) + ",," + number_text(f.seconds) + "\n";
}

std::string fmt(double v) {
  return html_escape(number_text(v));
}

std::string rule_text(const RealMeasure& m) {
  switch (m.rule) {
    case ToleranceRule::absolute:
      return "|d| &le; " + fmt(m.tolerance);
    case ToleranceRule::relative:
      return "|d| &le; " + fmt(100 * m.tolerance) + " %";
    case ToleranceRule::at_least:
      return "&ge; " + fmt(m.tolerance);
    case ToleranceRule::at_most:
      return "&le; " + fmt(m.tolerance);
  }
  return "";
}

}  // namespace

std::string real_csv(const ExperimentStats& e) {
  std::string text =
      "dataset,measure,unit,measured,reference,difference,rule,tolerance,within,source,path,"
      "error,seconds\n";
  for (const RealFigures& f : e.real) {
    if (!f.error.empty())
      text += csv_field(f.dataset) + ",,,,,,,,false,," + csv_field(f.path) + "," +
              csv_field(f.error) + "," + number_text(f.seconds) + "\n";
    for (const RealMeasure& m : f.measures) text += measure_row(f, m);
  }
  return text;
}

std::string real_json_text(const ExperimentStats& e) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const RealFigures& f : e.real) {
    nlohmann::ordered_json r = real_json(f);
    r["seconds"] = rounded_number(f.seconds);
    for (auto& m : r["measures"])
      for (const char* k : {"measured", "reference", "difference", "tolerance"})
        m[k] = rounded_number(m[k].get<double>());
    rows.push_back(std::move(r));
  }
  const nlohmann::ordered_json j = {
      {"experiment", e.name}, {"description", e.description}, {"datasets", std::move(rows)}};
  return json_text(j, 2) + "\n";
}

std::string real_html(const ExperimentStats& e) {
  std::string t =
      "<table><tr><th>dataset</th><th>measure</th><th>measured</th><th>reference</th>"
      "<th>difference</th><th>tolerance</th><th>within</th><th>reference from</th>"
      "<th>s</th></tr>\n";
  for (const RealFigures& f : e.real) {
    const std::string name =
        "<td title=\"" + html_escape(f.path) + "\">" + html_escape(f.dataset) + "</td>";
    if (!f.error.empty())
      t += "<tr>" + name + "<td colspan=7 style=\"text-align:left;color:#b00\">not measured: " +
           html_escape(f.error) + "</td><td></td></tr>\n";
    for (const RealMeasure& m : f.measures)
      t += "<tr>" + name + "<td>" + html_escape(m.measure) + " (" + html_escape(m.unit) +
           ")</td><td>" + fmt(m.measured) + "</td><td>" + fmt(m.reference) + "</td><td>" +
           fmt(m.difference()) + "</td><td style=\"white-space:nowrap\">" + rule_text(m) +
           "</td><td>" + (m.within() ? "yes" : "<b style=\"color:#b00\">no</b>") +
           "</td><td style=\"text-align:left\">" + html_escape(m.source) + "</td><td>" +
           html_escape(number_text(f.seconds)) + "</td></tr>\n";
  }
  return t + "</table>\n";
}

}  // namespace tofnav::eval
