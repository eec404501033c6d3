#pragma once
// The plots of the merged statistics, drawn by gnuplot through nav::plot_png (no shell, fixed
// file names in a private folder): per experiment OUT/<name>-axis, -centre (mean with SD bars,
// RMS, p95, and the thesis's two requirements as horizontal lines, requirements.hpp) and
// -recognition (recognition and false-pose rates), and for an experiment with navigation jobs
// -navigation (the final cup-angle errors per setting, signed, with +- the requirements' angle
// bounds), each as .png and .svg.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "eval/merge.hpp"
#include "eval/requirements.hpp"

namespace tofnav::eval {

struct PlotOptions {
  std::string gnuplot = "gnuplot";  ///< executable (PATH lookup)
  std::vector<Requirement> requirements = thesis_requirements();
};

/// The file names (without folder) of one experiment's plots, PNG and SVG.
std::vector<std::string> plot_names(const ExperimentStats& e);

Status write_plots(const std::vector<ExperimentStats>& stats, const std::filesystem::path& out,
                   const PlotOptions& options = {});

}  // namespace tofnav::eval
