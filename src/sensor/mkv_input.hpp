#pragma once
// Private to sensor: a Matroska file (or bytes in memory) opened by libavformat, and the
// streams of an Azure Kinect recording found in it.

#include <memory>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "sensor/mkv_libav.hpp"

namespace tofnav::sensor::detail {

/// An opened demuxer; owns the AVFormatContext and, for bytes in memory, its AVIOContext.
class MkvInput {
 public:
  static Result<std::unique_ptr<MkvInput>> open_file(const std::string& path);
  static Result<std::unique_ptr<MkvInput>> open_bytes(std::string bytes, const std::string& name);
  ~MkvInput();
  MkvInput(const MkvInput&) = delete;
  MkvInput& operator=(const MkvInput&) = delete;

  AVFormatContext* format() const { return fmt_; }
  const std::string& name() const { return name_; }
  /// When the Segment's declared size runs past the end of the file: what is missing, for the
  /// error after the last whole frame ("" for a whole file or a Segment of unknown size).
  const std::string& truncation() const { return truncation_; }

 private:
  MkvInput() = default;
  static int read(void* opaque, std::uint8_t* buf, int size);
  static std::int64_t seek(void* opaque, std::int64_t offset, int whence);

  AVFormatContext* fmt_ = nullptr;
  AVIOContext* io_ = nullptr;
  std::string bytes_;
  std::size_t pos_ = 0;
  std::string name_;
  std::string truncation_;
};

/// The truncation() text for a file of `file_size` bytes that starts with `head`.
std::string segment_truncation(std::string_view head, std::uint64_t file_size);

/// What the header of an Azure Kinect recording says.
struct AzureMkvLayout {
  int depth_stream = -1, ir_stream = -1;  ///< stream indexes; ir -1 when there is no IR track
  int width = 0, height = 0;              ///< of the depth (and IR) images
  std::string depth_mode;                 ///< K4A_DEPTH_MODE, from the tag or the size
  std::string calibration;                ///< the calibration.json attachment's bytes
};

/// Finds the DEPTH and IR tracks and the calibration attachment; errors name the file and what
/// is missing or wrong.
Result<AzureMkvLayout> read_azure_layout(const MkvInput& input);

}  // namespace tofnav::sensor::detail
