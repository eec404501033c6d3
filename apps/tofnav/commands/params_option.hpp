#pragma once
// `--params FILE` of the commands that run the instrument tracker (track, navigate, serve): its
// parameters from a JSON file, partial files allowed (see pipeline/params_json.hpp; `tofnav
// params` prints every default).

#include <string>

#include <CLI/CLI.hpp>

#include "command.hpp"
#include "pipeline/params_json.hpp"

namespace tofnav::app {

inline void add_params_option(CLI::App& cmd, std::string& path) {
  cmd.add_option("--params", path,
                 "Instrument tracker (and drf_anchor, background) parameters, JSON (partial "
                 "files allowed; `tofnav params` prints every default)");
}

/// The parameters of `path` over the defaults; the defaults when `path` is empty.
inline pipeline::PipelineParams pipeline_params_from(const std::string& path) {
  if (path.empty()) return {};
  Result<pipeline::PipelineParams> p = pipeline::load_pipeline_params(path);
  if (!p) throw CommandError{p.error()};
  return std::move(*p);
}

}  // namespace tofnav::app
