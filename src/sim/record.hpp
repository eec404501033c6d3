#pragma once
// Writes a simulation as a recording (sensor's RecordingWriter, docs/recording-format.md):
// depth, amplitude, colour, masks, groundtruth.jsonl, the object meshes as models/<name>.ply,
// and simulation.json (scene, preset, seed, per-frame workflow phases, the scene's metadata
// such as the thr landmarks; docs/simulator.md). Same request, same bytes.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "core/result.hpp"
#include "sim/simulator.hpp"

namespace tofnav::sim {

struct RecordOptions {
  bool overwrite = false;
  std::string generator = "tofnav simulate";
  /// Called after each frame with (frames done, total).
  std::function<void(int, int)> progress;
};

/// Renders every frame of `source` into the recording folder `dir`.
Status record_simulation(SimulatedSource& source, const std::filesystem::path& dir,
                         const RecordOptions& options = {});

/// A frame source that records as it goes: each frame of the simulation is written to `dir`
/// as it passes to the caller, and the recording is finished (simulation.json) after the last
/// one. The same bytes as record_simulation; for running a consumer (the demo's navigation)
/// while the frames are rendered instead of after. info().models name the recorded meshes.
/// A write error ends the stream with that error.
Result<std::unique_ptr<sensor::FrameSource>> make_recording_source(
    std::unique_ptr<SimulatedSource> source, const std::filesystem::path& dir,
    const RecordOptions& options = {});

}  // namespace tofnav::sim
