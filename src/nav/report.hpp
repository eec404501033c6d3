#pragma once
// The session report for the surgeon and the engineer: one self-contained HTML file (plain
// HTML and CSS, PNG plots embedded as data URIs) with the final angles, the Lewinnek diagram
// with the cup's trajectory, the angles over time, the registration and its residuals, and
// tracking status over time. Plots are drawn by gnuplot run as a separate process (Debian
// gnuplot-nox); without gnuplot the report still renders, with a note instead of the plots.
// I/O lives here only; the numbers come from the journal's SessionRecord.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "nav/journal.hpp"

namespace tofnav::nav {

struct ReportOptions {
  std::string gnuplot = "gnuplot";  ///< executable (PATH lookup); empty = no plots
  double gnuplot_timeout_s = 30.0;  ///< gnuplot is killed after this long (s)
  std::string title = "tofnav: hip navigation report";
};

struct ReportOutput {
  std::filesystem::path html;                ///< dir/report.html
  std::vector<std::filesystem::path> plots;  ///< the PNG files (also embedded in the HTML)
  bool plots_ok = false;
  std::string note;  ///< why plots are missing, if they are
};

Result<ReportOutput> write_report(const SessionRecord& record, const std::filesystem::path& dir,
                                  const ReportOptions& options = {});

}  // namespace tofnav::nav
