#pragma once
// Runs a program as a child process (no shell), stdin from /dev/null, stdout and stderr into a
// log file, and waits for it, killing it when it runs too long. Used for gnuplot.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace tofnav::nav {

struct ProcessOptions {
  std::filesystem::path cwd;  ///< the child's working folder; empty = ours
  double timeout_s = 30.0;    ///< SIGKILL after this long (wall clock); <= 0 = wait forever
};

struct ProcessResult {
  bool started = false;    ///< false: the program was not found or could not run
  int exit_code = -1;      ///< valid when started and not signalled
  int signal = 0;          ///< the signal that ended it, or 0
  bool timed_out = false;  ///< killed after options.timeout_s
  std::string error;       ///< why it did not start
};

/// `log` is opened by the child: relative to `options.cwd` when relative.
ProcessResult run_process(const std::vector<std::string>& argv, const std::filesystem::path& log,
                          const ProcessOptions& options = {});

}  // namespace tofnav::nav
