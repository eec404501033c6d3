#include "eval_children.hpp"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include "nav/run_process.hpp"

namespace tofnav::app::eval_command {
namespace {

namespace fs = std::filesystem;

/// The last non-empty line of the file at `path` (the child's error), or "".
std::string last_line(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line.find_first_not_of(" \r\t") != std::string::npos) last = line;
  return last;
}

/// Why the job's process failed, or nullopt when it succeeded.
std::optional<std::string> run_child(const fs::path& exe, const fs::path& dir,
                                     const std::string& id) {
  const fs::path folder = dir / "jobs" / id, log = folder / "log.txt";
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return folder.string() + ": cannot create: " + ec.message();
  nav::ProcessOptions options;
  options.timeout_s = 0;  // a job takes as long as its frames take
  const nav::ProcessResult r =
      nav::run_process({exe.string(), "eval", "job", dir.string(), id}, log, options);
  if (!r.started) return "job " + id + ": could not start " + exe.string() + ": " + r.error;
  if (r.exit_code == 0 && r.signal == 0) return std::nullopt;
  const std::string how =
      r.signal != 0 ? "signal " + std::to_string(r.signal) : "exit " + std::to_string(r.exit_code);
  return "job " + id + " failed (" + how + "): " + last_line(log) + " (log: " + log.string() + ")";
}

}  // namespace

Status run_job_processes(const fs::path& exe, const fs::path& dir,
                         const std::vector<std::string>& ids, int parallel,
                         const std::function<void(int, const std::string&)>& finished) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::string first_error;
  int count = 0;
  auto worker = [&] {
    for (;;) {
      if (failed) return;
      const std::size_t i = next++;
      if (i >= ids.size()) return;
      const std::optional<std::string> error = run_child(exe, dir, ids[i]);
      std::lock_guard<std::mutex> lock(mutex);
      if (error && !failed.exchange(true)) first_error = *error;
      if (finished) finished(++count, ids[i]);
    }
  };
  const int threads = std::clamp<int>(parallel, 1, std::max<int>(1, static_cast<int>(ids.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (failed) return fail(first_error);
  return ok_status();
}

}  // namespace tofnav::app::eval_command
