#pragma once
// The navigation jobs' table of an experiment (`phantom`): OUT/<experiment>-navigation.csv and
// .json, one row per setting (atlas subject) and a last row "all" over every job: the final
// cup-angle errors (signed, navigated - true: mean = trueness, SD = precision, RMS, max |e|),
// the navigation phase's RMS and max, false current readings and the Lewinnek share
// (navigation_stats.hpp). 9 significant digits, as tables.hpp.

#include <string>

#include "eval/merge.hpp"

namespace tofnav::eval {

/// The rows: every setting with navigation figures, then "all".
std::vector<std::pair<std::string, const NavigationStats*>> navigation_rows(
    const ExperimentStats& e);
std::string navigation_csv(const ExperimentStats& e);
std::string navigation_json_text(const ExperimentStats& e);

}  // namespace tofnav::eval
