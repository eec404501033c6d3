#include "sensor/json_fields.hpp"

#include <cmath>
#include <filesystem>

#include "core/json_parse.hpp"
#include "geometry/rigid.hpp"

namespace tofnav::sensor::detail {

using nlohmann::json;

void field_error(const std::string& where, const std::string& problem) {
  throw FieldError{(where.empty() ? std::string() : where + ": ") + problem};
}

std::string join(const std::string& where, std::string_view key) {
  return where.empty() ? std::string(key) : where + "." + std::string(key);
}

json parse_json(std::string_view text) {
  json root;
  JsonParseError error;
  if (!parse_json_named(text, root, error)) throw FieldError{error.message()};
  return root;
}

const json& require(const json& object, std::string_view key, const std::string& where) {
  if (!object.is_object())
    field_error(where, std::string("expected an object, got ") + object.type_name());
  const auto it = object.find(key);
  if (it == object.end()) field_error(join(where, key), "missing");
  return *it;
}

double get_number(const json& value, const std::string& where) {
  if (!value.is_number())
    field_error(where, std::string("expected a number, got ") + value.type_name());
  const double v = value.get<double>();
  if (!std::isfinite(v)) field_error(where, "not a finite number");
  return v;
}

long long get_integer(const json& value, const std::string& where, long long min, long long max) {
  long long v = 0;
  if (value.is_number_unsigned()) {
    const auto u = value.get<unsigned long long>();
    if (u > static_cast<unsigned long long>(max)) field_error(where, "out of range");
    v = static_cast<long long>(u);
  } else if (value.is_number_integer()) {
    v = value.get<long long>();
  } else if (value.is_number_float()) {
    const double d = value.get<double>();
    if (!(d == std::floor(d)) || d < -9.0e18 || d > 9.0e18)
      field_error(where, "expected an integer, got " + value.dump());
    v = static_cast<long long>(d);
  } else {
    field_error(where, std::string("expected an integer, got ") + value.type_name());
  }
  if (v < min || v > max) {
    field_error(where, std::to_string(v) + " is out of range [" + std::to_string(min) + ", " +
                           std::to_string(max) + "]");
  }
  return v;
}

std::string get_string(const json& value, const std::string& where) {
  if (!value.is_string())
    field_error(where, std::string("expected a string, got ") + value.type_name());
  return value.get<std::string>();
}

std::string get_relative_path(const json& value, const std::string& where) {
  const std::string s = get_string(value, where);
  if (s.empty()) field_error(where, "empty path");
  const std::filesystem::path p(s);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory())
    field_error(where, "\"" + s + "\" must be relative to the recording folder");
  for (const auto& part : p)
    if (part == "..") field_error(where, "\"" + s + "\" leaves the recording folder");
  return s;
}

Eigen::Isometry3d get_rigid(const json& value, const std::string& where) {
  const auto numbers = get_numbers<16>(value, where);
  const Eigen::Matrix4d m = geometry::matrix_from_row_major(numbers);
  if (const auto why = geometry::rigid_violation(m)) field_error(where, "not rigid: " + *why);
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

nlohmann::ordered_json rigid_to_json(const Eigen::Isometry3d& transform) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (double v : geometry::to_row_major(transform)) out.push_back(v);
  return out;
}

camera::PinholeCamera get_camera(const json& value, const std::string& where) {
  if (!value.is_object())
    field_error(where, std::string("expected a camera object, got ") + value.type_name());
  camera::PinholeCamera c;
  c.width =
      static_cast<int>(get_integer(require(value, "width", where), join(where, "width"), 1, 16384));
  c.height = static_cast<int>(
      get_integer(require(value, "height", where), join(where, "height"), 1, 16384));
  c.fx = get_number(require(value, "fx", where), join(where, "fx"));
  c.fy = get_number(require(value, "fy", where), join(where, "fy"));
  c.cx = get_number(require(value, "cx", where), join(where, "cx"));
  c.cy = get_number(require(value, "cy", where), join(where, "cy"));
  if (!(c.fx > 0)) field_error(join(where, "fx"), "must be positive");
  if (!(c.fy > 0)) field_error(join(where, "fy"), "must be positive");
  const auto d = get_numbers<5>(require(value, "distortion", where), join(where, "distortion"));
  c.distortion = {d[0], d[1], d[2], d[3], d[4]};
  return c;
}

nlohmann::ordered_json camera_to_json(const camera::PinholeCamera& c) {
  nlohmann::ordered_json out;
  out["width"] = c.width;
  out["height"] = c.height;
  out["fx"] = c.fx;
  out["fy"] = c.fy;
  out["cx"] = c.cx;
  out["cy"] = c.cy;
  out["distortion"] = nlohmann::ordered_json::array();
  for (double v : c.distortion.as_array()) out["distortion"].push_back(v);
  return out;
}

std::string camera_problem(const camera::PinholeCamera& c) {
  if (c.width <= 0 || c.height <= 0 || c.width > 16384 || c.height > 16384)
    return "size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
           " is not in 1..16384";
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
    return "focal lengths must be positive and finite";
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy)) return "principal point must be finite";
  for (double v : c.distortion.as_array())
    if (!std::isfinite(v)) return "distortion must be finite";
  return {};
}

}  // namespace tofnav::sensor::detail
