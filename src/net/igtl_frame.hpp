#pragma once
// What one processed frame sends over OpenIGTLink: its transforms and strings, one timestamp.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace tofnav::net {

/// A TRANSFORM message. The device name field holds 20 bytes: longer names are cut to 20.
struct IgtlTransform {
  std::string name;        ///< device name, PLUS convention (`ImpactorToReference`)
  Eigen::Isometry3d pose;  ///< translation in mm
};

/// All messages of one processed frame.
struct IgtlFrame {
  double timestamp_s = 0;  ///< capture time, seconds since the Unix epoch: every message carries it
  std::vector<IgtlTransform> transforms;  ///< TRANSFORM messages, device name = name
  /// STRING messages: device name, text (UTF-8, at most 65535 bytes: the STRING format's limit)
  std::vector<std::pair<std::string, std::string>> strings;
};

}  // namespace tofnav::net
