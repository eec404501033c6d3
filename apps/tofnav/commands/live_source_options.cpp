#include "commands/live_source_options.hpp"

#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "calib/calibrated_source.hpp"
#include "calib/rig_calibration.hpp"
#include "command.hpp"
#include "net/igtl_image_source.hpp"

namespace tofnav::app {
namespace {

std::atomic<bool> g_live_stop{false};
extern "C" void on_live_stop_signal(int) {
  g_live_stop.store(true);
}

}  // namespace

void add_live_source_options(CLI::App& cmd, LiveSourceOptions& o, bool with_duration) {
  cmd.add_option("--frames", o.frames, "Live source: stop after this many frames (0 = no limit)");
  if (with_duration)
    cmd.add_option("--duration", o.duration_s, "Live source: stop after this many seconds");
  cmd.add_option("--reconnect", o.reconnect_s,
                 "Live source: end when the server has been gone this many seconds")
      ->capture_default_str();
}

bool is_live_source(const std::string& source) {
  return net::is_igtl_uri(source);
}

void require_session_for_live(const std::string& source, const std::string& session) {
  const bool device = source.rfind("openni2://", 0) == 0 &&
                      !(source.size() >= 4 && source.compare(source.size() - 4, 4, ".oni") == 0);
  if (session.empty() && (is_live_source(source) || device))
    throw CommandError{
        "--session: a live source has no folder for the journal; give --session "
        "FILE.db"};
}

std::unique_ptr<sensor::FrameSource> open_live_source(const std::string& uri,
                                                      const std::string& calibration_file,
                                                      const LiveSourceOptions& o,
                                                      bool correct_depth) {
  auto parsed = net::parse_igtl_uri(uri);
  if (!parsed) throw CommandError{parsed.error()};
  if (calibration_file.empty())
    throw CommandError{uri +
                       ": IMAGE messages carry no camera model: give --calibration RIG.json (a "
                       "tofnav calibrate result for this camera)"};
  if (o.frames < 0 || o.duration_s < 0 || !(o.reconnect_s >= 0))
    throw CommandError{"--frames, --duration and --reconnect must not be negative"};
  auto calibration = calib::load_rig_calibration(calibration_file);
  if (!calibration) throw CommandError{"--calibration: " + calibration.error()};
  net::IgtlSourceOptions so;
  so.reconnect_s = o.reconnect_s;
  so.max_frames = o.frames;
  so.duration_s = o.duration_s;
  so.stop = o.stop;
  if (!o.stop) {
    g_live_stop.store(false);
    std::signal(SIGINT, on_live_stop_signal);
    std::signal(SIGTERM, on_live_stop_signal);
    so.stop = &g_live_stop;
  }
  so.on_event = [](const std::string& e) { spdlog::warn("{}", e); };
  auto source = net::IgtlImageSource::open(*parsed, calibration->rig, so);
  if (!source) throw CommandError{source.error()};
  std::unique_ptr<sensor::FrameSource> out = std::move(*source);
  if (!correct_depth) return out;
  auto calibrated = calib::with_calibration(std::move(out), std::move(*calibration));
  if (!calibrated)
    throw CommandError{"--calibration " + calibration_file + ": " + calibrated.error()};
  return std::move(*calibrated);
}

}  // namespace tofnav::app
