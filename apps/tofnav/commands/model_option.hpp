#pragma once
// `--model-units` and `--model-frame` of the commands that track a user's model mesh (track,
// navigate, serve, model check): one declaration, the same words everywhere.

#include <CLI/CLI.hpp>

#include "commands/tool_setup.hpp"

namespace tofnav::app {

inline void add_model_units_option(CLI::App& cmd, ModelOptions& o) {
  cmd.add_option("--model-units", o.units,
                 "Unit of the model mesh: mm, m or in (default: guessed from its size, said)")
      ->check(CLI::IsMember({"mm", "m", "in"}));
}

inline void add_model_options(CLI::App& cmd, ModelOptions& o) {
  add_model_units_option(cmd, o);
  cmd.add_option("--model-frame", o.frame,
                 "auto: a mesh whose cup centre or axis is off is moved into the model frame "
                 "(said); file: the file's frame as it is")
      ->check(CLI::IsMember({"auto", "file"}))
      ->capture_default_str();
}

}  // namespace tofnav::app
