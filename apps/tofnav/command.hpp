#pragma once
// Subcommands register themselves from their own file, inside a namespace of their own (the app
// is compiled in unity batches: two commands' `Options`, `run` and `registered` must not meet):
//
//   namespace tofnav::app::match_command {
//   namespace {
//   const bool registered = register_command(
//       {"match", "Find a model in a scene cloud", 30, [](CLI::App& cmd) {
//          auto opt = std::make_shared<Options>();
//          cmd.add_option("MODEL", opt->model, "...")->required();
//          return [opt] { return run(*opt); };
//        }});
//   }  // namespace
//   }  // namespace tofnav::app::match_command
//
// `setup` declares the options on the subcommand and returns what runs it (exit code).

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace tofnav::app {

struct Command {
  std::string name;
  std::string description;
  int order = 100;  ///< position in --help
  std::function<std::function<int()>(CLI::App&)> setup;
};

bool register_command(Command command);
const std::vector<Command>& commands();

/// Thrown by commands for a failure the user must read: printed as "tofnav <cmd>: <message>".
struct CommandError {
  std::string message;
  int exit_code = 1;
};

}  // namespace tofnav::app
