#pragma once
// Progress of a long command on stderr (with -q only in the --log-file, if any):
// on a terminal one line rewritten in place (`\r`); otherwise (a pipe, a log) one plain line
// per tenth of the total, so that a log holds about ten lines, not one line run together.

#include <chrono>
#include <string>

namespace tofnav::app {

class Progress {
 public:
  /// `what` names the work ("navigate"); `total` items (0 = unknown: a line per `every` items
  /// when not on a terminal).
  Progress(std::string what, int total, int every = 100);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress();

  /// `done` items finished; `detail` is appended to the line ("phase navigation").
  void update(int done, const std::string& detail = {});

 private:
  std::string line(int done, const std::string& detail) const;

  std::string what_;
  int total_ = 0, every_ = 100;
  int last_step_ = 0;  ///< the last tenth (or `every` block) printed as a plain line
  bool terminal_ = false, shown_ = false, open_line_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_draw_{};
};

}  // namespace tofnav::app
