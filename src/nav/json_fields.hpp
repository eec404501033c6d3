#pragma once
// Reading JSON fields with errors that name the field (internal to nav_io's .cpp files: this
// header pulls in nlohmann/json). Helpers throw FieldError; the public functions catch it and
// return an Error "<where>: field <path>: <problem>".

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/json_parse.hpp"
#include "core/result.hpp"

namespace tofnav::nav::json_fields {

using nlohmann::json;

struct FieldError {
  std::string field;
  std::string problem;
};

inline std::string join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

inline const json& object(const json& v, const std::string& field) {
  if (!v.is_object()) throw FieldError{field.empty() ? "(top level)" : field, "expected an object"};
  return v;
}

/// The member `key` of object `v` (at `parent`), or nullptr when absent.
inline const json* find(const json& v, const std::string& parent, const std::string& key) {
  object(v, parent);
  const auto it = v.find(key);
  return it == v.end() ? nullptr : &*it;
}

inline const json& at(const json& v, const std::string& parent, const std::string& key) {
  const json* m = find(v, parent, key);
  if (!m) throw FieldError{join(parent, key), "missing"};
  return *m;
}

inline double number(const json& v, const std::string& field) {
  if (!v.is_number()) throw FieldError{field, "expected a number"};
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw FieldError{field, "not finite"};
  return d;
}

inline long long integer(const json& v, const std::string& field) {
  if (!v.is_number_integer()) throw FieldError{field, "expected an integer"};
  if (v.is_number_unsigned() && v.get<unsigned long long>() > 9223372036854775807ull)
    throw FieldError{field, "integer out of range"};
  return v.get<long long>();
}

inline bool boolean(const json& v, const std::string& field) {
  if (!v.is_boolean()) throw FieldError{field, "expected true or false"};
  return v.get<bool>();
}

inline std::string string(const json& v, const std::string& field) {
  if (!v.is_string()) throw FieldError{field, "expected a string"};
  return v.get<std::string>();
}

inline Eigen::Vector3d vec3(const json& v, const std::string& field) {
  if (!v.is_array() || v.size() != 3) throw FieldError{field, "expected an array of 3 numbers"};
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i)
    out[i] = number(v[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
  return out;
}

inline json to_json(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

/// Optional number member with a default.
inline double number_or(const json& v, const std::string& parent, const std::string& key,
                        double fallback) {
  const json* m = find(v, parent, key);
  return m ? number(*m, join(parent, key)) : fallback;
}

/// Parses `text`; a syntax error names the byte offset.
inline json parse(const std::string& text) {
  json root;
  JsonParseError e;
  if (parse_json_named(text, root, e)) return root;
  if (e.out_of_range)
    throw FieldError{e.field, e.problem + " (byte " + std::to_string(e.byte) + ")"};
  throw FieldError{"", "invalid JSON at byte " + std::to_string(e.byte)};
}

/// "<where>: field <f>: <problem>" or "<where>: <problem>" for whole-document problems.
inline Error to_error(const std::string& where, const FieldError& e) {
  if (e.field.empty()) return fail(where + ": " + e.problem);
  return fail(where + ": field " + e.field + ": " + e.problem);
}

}  // namespace tofnav::nav::json_fields
