#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

#include <spdlog/spdlog.h>

#include "log.hpp"

namespace tofnav::app {

Progress::Progress(std::string what, int total, int every)
    : what_(std::move(what)),
      total_(total),
      every_(every > 0 ? every : 100),
      terminal_(isatty(STDERR_FILENO) == 1),
      shown_(info_on_stderr()) {}

Progress::~Progress() {
  if (open_line_) std::fputc('\n', stderr);
}

std::string Progress::line(int done, const std::string& detail) const {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char buf[160];
  if (total_ > 0) {
    std::snprintf(buf, sizeof buf, "%s %d/%d (%d %%), %.1f s", what_.c_str(), done, total_,
                  100 * done / total_, s);
  } else {
    std::snprintf(buf, sizeof buf, "%s %d, %.1f s", what_.c_str(), done, s);
  }
  return detail.empty() ? std::string(buf) : std::string(buf) + ", " + detail;
}

void Progress::update(int done, const std::string& detail) {
  // The plain lines: each tenth of a known total, each `every` items of an unknown one.
  const int step = total_ > 0 ? 10 * done / total_ : done / every_;
  const bool new_step = step > last_step_;
  if (new_step) last_step_ = step;
  if (!shown_) {  // -q: the log file alone, if any
    if (new_step) log_to_file_only(line(done, detail));
    return;
  }
  if (!terminal_) {
    if (new_step) spdlog::info(line(done, detail));
    return;
  }
  if (new_step) log_to_file_only(line(done, detail));
  const auto now = std::chrono::steady_clock::now();
  const bool last = total_ > 0 && done >= total_;
  if (!last && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  std::fprintf(stderr, "\r%s    ", line(done, detail).c_str());
  open_line_ = !last;
  if (last) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace tofnav::app
