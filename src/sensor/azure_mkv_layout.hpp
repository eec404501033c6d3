#pragma once
// Private to sensor: the Azure Kinect record file format (Microsoft, "Azure Kinect recording file
// format"; Orbbec's Femto Bolt / Mega SDK writes the same), as the reader and writer share it.
//
//   tracks  DEPTH, IR : codec V_MS/VFW/FOURCC (BITMAPINFOHEADER), fourcc "b16g" = 16-bit
//                       big-endian grey; depth in mm, 0 = invalid; one block per capture,
//                       depth and IR of a capture at the same timestamp
//           COLOR, IMU: not read by tofnav
//   attachment calibration.json: the device's raw calibration (azure_kinect.hpp)
//   tags    K4A_DEPTH_MODE (NFOV_UNBINNED ...) and K4A_IR_MODE on their tracks,
//           K4A_CALIBRATION_FILE on the attachment, K4A_START_OFFSET_NS and others globally

#include <string>

namespace tofnav::sensor::detail {

inline constexpr const char* kDepthTrack = "DEPTH";
inline constexpr const char* kIrTrack = "IR";
inline constexpr const char* kCalibrationFile = "calibration.json";
inline constexpr char kB16g[4] = {'b', '1', '6', 'g'};

/// K4A_DEPTH_MODE name of a depth image size; "" for a size no depth mode has.
inline std::string azure_depth_mode(int width, int height) {
  if (width == 640 && height == 576) return "NFOV_UNBINNED";
  if (width == 320 && height == 288) return "NFOV_2X2BINNED";
  if (width == 1024 && height == 1024) return "WFOV_UNBINNED";
  if (width == 512 && height == 512) return "WFOV_2X2BINNED";
  return "";
}

}  // namespace tofnav::sensor::detail
