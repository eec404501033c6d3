#pragma once
// `tofnav eval EXPERIMENT --jobs N`: a plan's jobs run as child processes, N at a time, each the
// command its jobs.txt line runs (`tofnav eval job DIR ID`), so that the single-machine run uses
// every core and its results are those of GNU parallel on jobs.txt.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace tofnav::app::eval_command {

/// Runs `exe eval job DIR ID` for every id, `parallel` at a time, each logging into
/// DIR/jobs/ID/log.txt; `finished(count, id)` after each job ends (serialised). No job is
/// started after one fails; the error names the first failed job, its exit and its log.
Status run_job_processes(const std::filesystem::path& exe, const std::filesystem::path& dir,
                         const std::vector<std::string>& ids, int parallel,
                         const std::function<void(int, const std::string&)>& finished);

}  // namespace tofnav::app::eval_command
