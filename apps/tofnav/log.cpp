#include "log.hpp"

#include <memory>
#include <vector>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "command.hpp"

namespace tofnav::app {
namespace {

std::shared_ptr<spdlog::logger>& file_logger() {
  static std::shared_ptr<spdlog::logger> logger;
  return logger;
}

spdlog::level::level_enum& stderr_level() {
  static spdlog::level::level_enum level = spdlog::level::info;
  return level;
}

}  // namespace

void setup_logging(const LogOptions& o) {
  // The file keeps info and above whatever -q says; -v adds the per-frame stages to both.
  const spdlog::level::level_enum level = o.verbose ? spdlog::level::debug : spdlog::level::info;
  stderr_level() = o.quiet ? spdlog::level::err : level;
  auto stderr_sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  stderr_sink->set_pattern("%v");
  stderr_sink->set_level(stderr_level());
  std::vector<spdlog::sink_ptr> sinks{stderr_sink};
  if (!o.file.empty()) {
    std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file_sink;
    try {
      file_sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(o.file, false);
    } catch (const spdlog::spdlog_ex& e) {
      throw CommandError{"--log-file " + o.file + ": cannot open for writing (" + e.what() + ")"};
    }
    file_sink->set_pattern("%Y-%m-%d %H:%M:%S.%e [%l] %v");
    sinks.push_back(file_sink);
    file_logger() = std::make_shared<spdlog::logger>("tofnav-file", file_sink);
    file_logger()->set_level(level);
    file_logger()->flush_on(spdlog::level::trace);
  }
  auto logger = std::make_shared<spdlog::logger>("tofnav", sinks.begin(), sinks.end());
  logger->set_level(level);
  logger->flush_on(spdlog::level::trace);  // a log read while the command runs, or after a crash
  spdlog::set_default_logger(logger);
}

void log_to_file_only(const std::string& message) {
  if (file_logger()) file_logger()->info(message);
}

bool info_on_stderr() {
  return stderr_level() <= spdlog::level::info;
}

bool has_log_file() {
  return file_logger() != nullptr;
}

}  // namespace tofnav::app
