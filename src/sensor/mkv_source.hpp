#pragma once
// Azure Kinect / Orbbec Femto recordings (.mkv, the vendors' record file format: Matroska with
// tracks DEPTH and IR in 16-bit big-endian grey "b16g" and the device calibration attached as
// calibration.json; see azure_mkv_layout.hpp), read and written through libavformat.
//
//   auto source = open_mkv("capture.mkv");   // or open_source("capture.mkv")
//   while (auto frame = (*source)->next()) ...
//
// A frame is one DEPTH block (depth in mm) with the IR block of the same timestamp as its
// amplitude; t_ms is the block's timestamp; Frame::index counts depth blocks from 0. The depth
// camera is the calibration's depth camera for the recording's depth mode, fitted as for a PNG
// folder (azure_kinect.hpp). COLOR and IMU tracks are ignored.

#include <filesystem>
#include <memory>
#include <string>

#include "core/result.hpp"
#include "sensor/frame_source.hpp"

namespace tofnav::sensor {

/// True for a path whose extension is .mkv (any case): what open_source() sends here.
bool is_mkv_path(const std::filesystem::path& path);

/// Opens a recording. Errors name the file and the problem: not Matroska, no DEPTH track, a
/// codec other than b16g, a size no depth mode has, no calibration.json attachment or a bad one.
/// A damaged or truncated block is an Error for its frame (next() then goes on); a file that
/// ends inside its data is reported as truncated once, then next() ends.
Result<std::unique_ptr<FrameSource>> open_mkv(const std::filesystem::path& file);

/// The same from bytes in memory; `name` stands for the file in messages.
Result<std::unique_ptr<FrameSource>> open_mkv_bytes(std::string bytes, const std::string& name);

struct MkvWriteOptions {
  /// Azure Kinect raw calibration JSON attached as calibration.json; empty: none (a file that
  /// open_mkv() refuses: for tests of that error).
  std::filesystem::path calibration = {};
  bool overwrite = false;  ///< replace an existing file
};

struct MkvWriteSummary {
  int frames = 0;                     ///< depth blocks written
  int ir_frames = 0;                  ///< IR blocks written
  std::string depth_mode;             ///< K4A_DEPTH_MODE written, e.g. "NFOV_UNBINNED"
  double max_time_rounding_ms = 0.0;  ///< libavformat's Matroska muxer keeps whole ms
};

/// Writes the frames of `source` (depth, and amplitude as IR) in the vendors' layout. The depth
/// unit must be 1 mm and the depth size one of the Azure Kinect depth modes (640x576, 320x288,
/// 1024x1024, 512x512). Timestamps are rounded to whole ms (the muxer's time base). A damaged
/// source frame stops the writer with its error; the partial file is removed.
Result<MkvWriteSummary> write_azure_mkv(FrameSource& source, const std::filesystem::path& out,
                                        const MkvWriteOptions& options = {});

}  // namespace tofnav::sensor
