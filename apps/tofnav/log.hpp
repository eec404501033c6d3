#pragma once
// The app's one logger (spdlog's default logger): messages to stderr at the level -v / -q set,
// and to a log file (--log-file, with time stamps and levels, info and above even with -q)
// when one is given.
//   error   always shown: what failed (also with -q)
//   warn    something was skipped or guessed (a damaged frame)
//   info    what a command did (files written, summaries), progress
//   debug   per-frame stages (-v)
// Results a command was asked for go to stdout, never through the logger.

#include <string>

namespace tofnav::app {

struct LogOptions {
  bool verbose = false;  ///< -v: per-frame stages (debug)
  bool quiet = false;    ///< -q: errors only on stderr (the log file still gets info)
  std::string file;      ///< --log-file: also write every shown message here; empty = none
};

/// Sets up the default logger. Throws CommandError when the log file cannot be opened.
void setup_logging(const LogOptions& options);

/// Writes `message` at info level to the log file only (progress on a terminal, whose `\r`
/// lines stay out of the file); nothing without a log file.
void log_to_file_only(const std::string& message);

/// Info messages are shown on stderr (not -q).
bool info_on_stderr();
/// A --log-file was given.
bool has_log_file();

}  // namespace tofnav::app
