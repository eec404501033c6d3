// tofnav: markerless ToF tracking and navigation for computer-assisted hip surgery.
// Exit codes: 0 success, 1 usage or input (a bad option, an unreadable or invalid file),
// 2 internal (an unexpected exception: a bug).

#include <exception>
#include <functional>
#include <map>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "command.hpp"
#include "log.hpp"
#include "version.hpp"

namespace {

constexpr int kExitUsageOrInput = 1;
constexpr int kExitInternal = 2;

constexpr const char* kExitCodesFooter =
    "Exit codes: 0 success; 1 usage or input error (a bad option, a missing, unreadable or "
    "invalid file); 2 internal error (a bug: please report it with the command line).";

/// Runs the chosen subcommand; a CommandError is the user's to read, anything else a bug.
int run_subcommand(CLI::App& sub, const std::function<int()>& runner) {
  try {
    return runner();
  } catch (const tofnav::app::CommandError& e) {
    spdlog::error("tofnav {}: {}", sub.get_name(), e.message);
    return e.exit_code;
  } catch (const std::exception& e) {
    spdlog::error("tofnav {}: internal error: {}", sub.get_name(), e.what());
    return kExitInternal;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tofnav " TOFNAV_VERSION
               " - markerless optical tracking and navigation for hip surgery (ToF + colour)"};
  app.set_version_flag("--version", "tofnav " TOFNAV_VERSION " (" TOFNAV_GIT_HASH ")");
  app.require_subcommand(1);
  app.footer(kExitCodesFooter);
  tofnav::app::LogOptions log;
  app.add_flag("-v,--verbose", log.verbose, "More log output: the per-frame stages");
  app.add_flag("-q,--quiet", log.quiet, "Only errors on stderr (results still go to stdout)");
  app.add_option("--log-file", log.file, "Also write the log (with times and levels) to this file");

  std::map<CLI::App*, std::function<int()>> runners;
  for (const auto& command : tofnav::app::commands()) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    sub->footer(kExitCodesFooter);
    runners[sub] = command.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11's own codes (105, 106 ...) are folded into ours: --help is 0, a usage error 1.
    return app.exit(e) == 0 ? 0 : kExitUsageOrInput;
  }
  try {
    tofnav::app::setup_logging(log);
  } catch (const tofnav::app::CommandError& e) {
    spdlog::error("tofnav: {}", e.message);
    return kExitUsageOrInput;
  }
  for (CLI::App* sub : app.get_subcommands()) return run_subcommand(*sub, runners.at(sub));
  return kExitUsageOrInput;
}
