#pragma once
// Runs a shell command line for the end-to-end command tests: its exit code and its stdout.

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace tofnav::test {

struct CommandRun {
  int exit_code = -1;
  std::string out;
};

/// Runs `command` through the shell (append " 2>&1" to capture stderr too).
inline CommandRun run_command(const std::string& command) {
  CommandRun r;
  FILE* p = popen(command.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace tofnav::test
