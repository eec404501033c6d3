#pragma once
// The `real` experiment's table (real_figures.hpp): OUT/real.csv and OUT/real.json, one row per
// dataset and measure (measured, reference, difference, rule, tolerance, within, source, the
// dataset's folder), a dataset that could not be measured as one row with its error; the
// measurement's wall time comes last (it differs between runs). And its HTML table.

#include <string>

#include "eval/merge.hpp"

namespace tofnav::eval {

/// Whether `e` is an experiment of real datasets (its tables are these, not the pose tables).
inline bool is_real_experiment(const ExperimentStats& e) {
  return !e.real.empty();
}

std::string real_csv(const ExperimentStats& e);
std::string real_json_text(const ExperimentStats& e);
std::string real_html(const ExperimentStats& e);

}  // namespace tofnav::eval
