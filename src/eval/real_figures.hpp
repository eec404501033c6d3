#pragma once
// What a job of the `real` experiment measured on one real dataset of shared/data: each figure
// beside its published reference, their difference and whether it is within the tolerance the
// dataset's own test uses (tests/pose/cloud_match_test.cpp, tests/calib/*). In a job's
// result.json as "real":
//
//   {"dataset", "path", "error", "seconds",
//    "measures": [{"measure", "unit", "measured", "reference", "difference", "rule",
//                  "tolerance", "within", "source"}, ...]}
//
// A dataset that could not be measured (its folder missing, a file unreadable) keeps its error
// and no measures: the other datasets are still merged.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.hpp"

namespace tofnav::eval {

/// How a measure is judged against its tolerance.
enum class ToleranceRule {
  absolute,  ///< |measured - reference| <= tolerance
  relative,  ///< |measured - reference| <= tolerance x |reference|
  at_least,  ///< measured >= tolerance (a bound; the reference is the published value)
  at_most,   ///< measured <= tolerance
};

struct RealMeasure {
  std::string measure;   ///< "fx", "rotation_error"
  std::string unit;      ///< "px", "deg", "mm", "share"
  double measured = 0;   ///< what tofnav's code gives today
  double reference = 0;  ///< the published value (or the truth: identity = 0)
  ToleranceRule rule = ToleranceRule::absolute;
  double tolerance = 0;  ///< as `rule` says; the one the dataset's test uses
  std::string source;    ///< where the reference comes from (file, README)
  double difference() const { return measured - reference; }
  bool within() const;
};

struct RealFigures {
  std::string dataset;                ///< folder name under shared/data
  std::string path;                   ///< the folder used
  std::string error;                  ///< non-empty: not measured, and why
  double seconds = 0;                 ///< wall time of the job's measurement
  std::vector<RealMeasure> measures;  ///< empty when `error`
};

const char* to_string(ToleranceRule rule);
Result<ToleranceRule> tolerance_rule_from(const std::string& text);

nlohmann::ordered_json real_json(const RealFigures& f);
/// `j` read back; `where` names it in errors ("result.json: real").
Result<RealFigures> parse_real(const nlohmann::json& j, const std::string& where);

}  // namespace tofnav::eval
