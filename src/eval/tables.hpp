#pragma once
// The merged statistics as files: OUT/<experiment>.csv and OUT/<experiment>.json, one row per
// setting. Numbers are printed with 9 significant digits, so that the same results give the
// same bytes whoever merges them; the timing columns (ms_*) come last, since they are measured
// and differ between runs.

#include <filesystem>
#include <string>

#include "core/result.hpp"
#include "eval/merge.hpp"

namespace tofnav::eval {

std::string stats_csv(const ExperimentStats& e);
std::string stats_json_text(const ExperimentStats& e);
/// Writes both files of every experiment into `out`, and an experiment's navigation table
/// (navigation_tables.hpp) when it has navigation jobs.
Status write_tables(const std::vector<ExperimentStats>& stats, const std::filesystem::path& out);

}  // namespace tofnav::eval
