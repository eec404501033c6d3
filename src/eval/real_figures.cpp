#include "eval/real_figures.hpp"

#include <cmath>

#include "eval/json_fields.hpp"

namespace tofnav::eval {
namespace {

namespace jf = json_fields;

Result<RealMeasure> parse_measure(const nlohmann::json& j, const std::string& where) {
  RealMeasure m;
  std::string rule;
  for (auto [key, field] : {std::pair{"measure", &m.measure},
                            {"unit", &m.unit},
                            {"rule", &rule},
                            {"source", &m.source}}) {
    auto t = jf::text(j, key, where);
    if (!t) return t.take_error();
    *field = *t;
  }
  for (auto [key, field] : {std::pair{"measured", &m.measured},
                            {"reference", &m.reference},
                            {"tolerance", &m.tolerance}}) {
    auto v = jf::number(j, key, where);
    if (!v) return v.take_error();
    *field = *v;
  }
  auto r = tolerance_rule_from(rule);
  if (!r) return fail(where + ".rule: " + r.error());
  m.rule = *r;
  return m;
}

}  // namespace

bool RealMeasure::within() const {
  const double d = std::abs(difference());
  switch (rule) {
    case ToleranceRule::absolute:
      return d <= tolerance;
    case ToleranceRule::relative:
      return d <= tolerance * std::abs(reference);
    case ToleranceRule::at_least:
      return measured >= tolerance;
    case ToleranceRule::at_most:
      return measured <= tolerance;
  }
  return false;
}

const char* to_string(ToleranceRule rule) {
  switch (rule) {
    case ToleranceRule::absolute:
      return "abs";
    case ToleranceRule::relative:
      return "rel";
    case ToleranceRule::at_least:
      return "min";
    case ToleranceRule::at_most:
      return "max";
  }
  return "abs";
}

Result<ToleranceRule> tolerance_rule_from(const std::string& text) {
  for (ToleranceRule r : {ToleranceRule::absolute, ToleranceRule::relative, ToleranceRule::at_least,
                          ToleranceRule::at_most})
    if (text == to_string(r)) return r;
  return fail("'" + text + "' is not abs, rel, min or max");
}

nlohmann::ordered_json real_json(const RealFigures& f) {
  nlohmann::ordered_json measures = nlohmann::ordered_json::array();
  for (const RealMeasure& m : f.measures)
    measures.push_back({{"measure", m.measure},
                        {"unit", m.unit},
                        {"measured", m.measured},
                        {"reference", m.reference},
                        {"difference", m.difference()},
                        {"rule", to_string(m.rule)},
                        {"tolerance", m.tolerance},
                        {"within", m.within()},
                        {"source", m.source}});
  return {{"dataset", f.dataset},
          {"path", f.path},
          {"error", f.error},
          {"seconds", f.seconds},
          {"measures", std::move(measures)}};
}

Result<RealFigures> parse_real(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) return fail(where + ": not an object");
  RealFigures f;
  for (auto [key, field] :
       {std::pair{"dataset", &f.dataset}, {"path", &f.path}, {"error", &f.error}}) {
    auto t = jf::text(j, key, where);
    if (!t) return t.take_error();
    *field = *t;
  }
  auto seconds = jf::number(j, "seconds", where);
  if (!seconds) return seconds.take_error();
  f.seconds = *seconds;
  auto measures = jf::member(j, "measures", where);
  if (!measures) return measures.take_error();
  if (!(*measures)->is_array()) return fail(where + ".measures: not an array");
  for (std::size_t i = 0; i < (*measures)->size(); ++i) {
    auto m = parse_measure((**measures)[i], where + ".measures[" + std::to_string(i) + "]");
    if (!m) return m.take_error();
    f.measures.push_back(std::move(*m));
  }
  if (f.dataset.empty()) return fail(where + ".dataset: empty");
  return f;
}

}  // namespace tofnav::eval
