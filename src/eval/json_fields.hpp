#pragma once
// Checked reads of JSON fields for the eval files: each error names `where` (file and JSON
// path) and the field's problem.

#include <cstdint>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/result.hpp"

namespace tofnav::eval::json_fields {

Result<const nlohmann::json*> member(const nlohmann::json& j, const std::string& key,
                                     const std::string& where);
Result<double> number(const nlohmann::json& j, const std::string& key, const std::string& where);
Result<std::int64_t> integer(const nlohmann::json& j, const std::string& key,
                             const std::string& where);
Result<std::string> text(const nlohmann::json& j, const std::string& key, const std::string& where);
Result<bool> boolean(const nlohmann::json& j, const std::string& key, const std::string& where);
/// 16 numbers, row-major, whose top-left 3 x 3 is a rotation (within 1e-6).
Result<Eigen::Isometry3d> pose(const nlohmann::json& j, const std::string& where);
std::vector<double> row_major(const Eigen::Isometry3d& pose);

}  // namespace tofnav::eval::json_fields
