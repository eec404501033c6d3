#pragma once
// The few values of a PLUS configuration or results file (XML) that the `real` experiment
// compares with: a <Transform From=".." To=".." Matrix=".." Error=".."/> and the Position of
// the <Landmark> elements. Read as text (the attributes' values only, no XML library); errors
// name the file and what is missing.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/result.hpp"

namespace tofnav::eval {

struct PlusTransform {
  Eigen::Isometry3d from_to_to = Eigen::Isometry3d::Identity();
  double error = 0;  ///< the file's Error attribute (PLUS: the calibration's residual, mm)
};

Result<PlusTransform> plus_transform(const std::filesystem::path& file, const std::string& from,
                                     const std::string& to);
/// The Position of every <Landmark> of the file's first <Landmarks> block, in order.
Result<std::vector<Eigen::Vector3d>> plus_landmarks(const std::filesystem::path& file);

}  // namespace tofnav::eval
