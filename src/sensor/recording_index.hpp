#pragma once
// Private to sensor: what open_recording() / open_png_folder() learn before reading any pixel,
// and how one frame is then read. Both kinds of folder become a RecordingIndex.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "sensor/frame.hpp"
#include "sensor/frame_source.hpp"

namespace tofnav::sensor::detail {

struct FrameEntry {
  int index = 0;
  double t_ms = 0.0;
  std::filesystem::path depth, amplitude, color, mask;  ///< absolute; empty = none
  /// Objects of the frame's groundtruth.jsonl line, when there is one.
  std::optional<std::map<std::string, ObjectTruth>> objects;
  std::string problem;  ///< non-empty: the frame is damaged (found while opening)
};

struct RecordingIndex {
  std::filesystem::path dir;
  /// Recordings: the folder (canonical) that every frame file must resolve inside, symlinks
  /// followed; empty = not checked (plain PNG folders may link their frames from elsewhere).
  std::filesystem::path contained_in;
  SourceInfo info;
  std::vector<FrameEntry> frames;
  std::vector<std::string> problems;
  std::string generator;
  std::optional<std::uint64_t> seed;
};

/// ok unless `file` (symlinks followed) resolves outside index.contained_in; missing files pass.
Status check_inside(const RecordingIndex& index, const std::filesystem::path& file);

/// Reads and checks the frame's files against the rig (sizes, bit depths, mask ids).
Result<Frame> read_frame(const RecordingIndex& index, const FrameEntry& entry);

}  // namespace tofnav::sensor::detail
