#pragma once
// Every source of frames -- a recording, the simulator, later a live ToF device -- is a
// FrameSource. Consumers (the pipeline, `tofnav track`, the tests) see nothing else.

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "camera/rig.hpp"
#include "core/result.hpp"
#include "sensor/frame.hpp"

namespace tofnav::sensor {

struct SourceInfo {
  camera::Rig rig;                      ///< cameras, extrinsics, depth unit
  std::map<int, std::string> mask_ids;  ///< mask pixel value -> object name
  std::optional<int> frame_count;       ///< when known in advance
  std::string description;              ///< e.g. "recording /data/lab-700", "simulator: lab"
  /// Identifies a recording by its content, not its path: FNV-1a 64 of recording.json and the
  /// first frame's depth file, as 16 hex digits ("" for sources that have none).
  std::string content_id;
  /// Meshes of the objects in view, by object name ("impactor" -> ".../models/impactor.ply").
  /// A recording reader gives absolute paths; a writer copies each file into the recording.
  std::map<std::string, std::filesystem::path> models;
  /// Frames arrive in real time (a device, a network stream): a consumer takes them as they
  /// come and must not pace them by t_ms as it paces a recording's replay.
  bool live = false;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const SourceInfo& info() const = 0;
  /// The next frame; an Error for a damaged frame (the message names file and problem, and the
  /// source has moved past it, so the caller may go on); std::nullopt at the end.
  virtual std::optional<Result<Frame>> next() = 0;
};

}  // namespace tofnav::sensor
