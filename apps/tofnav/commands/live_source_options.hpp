#pragma once
// The sources that are not folders: igtl://HOST:PORT?depth=NAME[&amplitude=NAME] (an OpenIGTLink
// IMAGE stream, docs/sources.md) opened with the camera model of a rig calibration, and the
// options that end a live stream (--frames, --duration, --reconnect; SIGINT ends it too).

#include <atomic>
#include <memory>
#include <string>

#include "sensor/frame_source.hpp"

namespace CLI {
class App;
}

namespace tofnav::app {

struct LiveSourceOptions {
  int frames = 0;          ///< --frames: stop after this many frames (0 = no limit)
  double duration_s = 0;   ///< --duration: stop after this long, s (0 = no limit)
  double reconnect_s = 5;  ///< --reconnect: end when the server is gone this long, s
  /// Set by the command's own SIGINT handler (serve); when null, opening a live source installs
  /// a SIGINT / SIGTERM handler that ends the stream (the command then finishes as at its end).
  std::atomic<bool>* stop = nullptr;
};

/// --frames, --reconnect and (`with_duration`) --duration on `cmd`.
void add_live_source_options(CLI::App& cmd, LiveSourceOptions& options, bool with_duration);

/// Whether `source` names a live source (igtl://...) rather than a folder.
bool is_live_source(const std::string& source);

/// Throws CommandError when `source` is live and no --session is given (a journal needs a
/// place; a folder source keeps it beside the recording).
void require_session_for_live(const std::string& source, const std::string& session);

/// The live source `uri`, its rig from `calibration_file` (required: IMAGE carries no
/// intrinsics); with `correct_depth`, its ToF distance correction applied to every frame.
/// Throws CommandError naming the URI, the file or the server's problem.
std::unique_ptr<sensor::FrameSource> open_live_source(const std::string& uri,
                                                      const std::string& calibration_file,
                                                      const LiveSourceOptions& options,
                                                      bool correct_depth = true);

}  // namespace tofnav::app
