#include "eval/json_fields.hpp"

#include <cmath>

namespace tofnav::eval::json_fields {

Result<const nlohmann::json*> member(const nlohmann::json& j, const std::string& key,
                                     const std::string& where) {
  if (!j.is_object()) return fail(where + ": not a JSON object");
  const auto it = j.find(key);
  if (it == j.end()) return fail(where + ": no field \"" + key + "\"");
  return &*it;
}

Result<double> number(const nlohmann::json& j, const std::string& key, const std::string& where) {
  auto m = member(j, key, where);
  if (!m) return m.take_error();
  if (!(*m)->is_number() || !std::isfinite((*m)->get<double>()))
    return fail(where + "." + key + ": not a finite number");
  return (*m)->get<double>();
}

Result<std::int64_t> integer(const nlohmann::json& j, const std::string& key,
                             const std::string& where) {
  auto m = member(j, key, where);
  if (!m) return m.take_error();
  if (!(*m)->is_number_integer()) return fail(where + "." + key + ": not an integer");
  return (*m)->get<std::int64_t>();
}

Result<std::string> text(const nlohmann::json& j, const std::string& key,
                         const std::string& where) {
  auto m = member(j, key, where);
  if (!m) return m.take_error();
  if (!(*m)->is_string()) return fail(where + "." + key + ": not a string");
  return (*m)->get<std::string>();
}

Result<bool> boolean(const nlohmann::json& j, const std::string& key, const std::string& where) {
  auto m = member(j, key, where);
  if (!m) return m.take_error();
  if (!(*m)->is_boolean()) return fail(where + "." + key + ": not true or false");
  return (*m)->get<bool>();
}

Result<Eigen::Isometry3d> pose(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 16) return fail(where + ": not an array of 16 numbers");
  Eigen::Matrix4d m;
  for (std::size_t i = 0; i < 16; ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>()))
      return fail(where + "[" + std::to_string(i) + "]: not a finite number");
    m(static_cast<int>(i / 4), static_cast<int>(i % 4)) = j[i].get<double>();
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6) ||
      !(std::abs(r.determinant() - 1) < 1e-6) ||
      !(m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(1e-9))
    return fail(where + ": not a rigid transform");
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.matrix() = m;
  return p;
}

std::vector<double> row_major(const Eigen::Isometry3d& pose) {
  std::vector<double> v;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.push_back(pose.matrix()(r, c));
  return v;
}

}  // namespace tofnav::eval::json_fields
