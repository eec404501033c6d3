#pragma once
// Private to calib: typed JSON field access whose errors name the field path; parsing code
// throws FieldError inside a .cpp and turns it into an Error (prefixed with the file) at the API.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/json_parse.hpp"
#include "core/result.hpp"

namespace tofnav::calib::detail {

struct FieldError {
  std::string message;
};

[[noreturn]] inline void field_error(const std::string& where, const std::string& problem) {
  throw FieldError{where.empty() ? problem : where + ": " + problem};
}

inline std::string join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

inline const nlohmann::json& require(const nlohmann::json& object, const std::string& key,
                                     const std::string& where) {
  if (!object.is_object()) field_error(where, "expected an object");
  const auto it = object.find(key);
  if (it == object.end()) field_error(join(where, key), "missing");
  return *it;
}

inline double get_number(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number()) field_error(where, std::string("expected a number, got ") + v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x)) field_error(where, "not finite");
  return x;
}

inline double get_positive(const nlohmann::json& v, const std::string& where) {
  const double x = get_number(v, where);
  if (!(x > 0)) field_error(where, "must be positive, got " + std::to_string(x));
  return x;
}

inline int get_int(const nlohmann::json& v, const std::string& where, int min, int max) {
  if (!v.is_number_integer()) {
    field_error(where, std::string("expected an integer, got ") + v.type_name());
  }
  const long long x = v.get<long long>();
  if (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(max))
    field_error(where, "must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                           "], got " + v.dump());
  if (x < min || x > max) {
    field_error(where, "must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                           "], got " + std::to_string(x));
  }
  return static_cast<int>(x);
}

inline std::string get_string(const nlohmann::json& v, const std::string& where) {
  if (!v.is_string()) field_error(where, std::string("expected a string, got ") + v.type_name());
  return v.get<std::string>();
}

/// Parses `text` as JSON and hands it to `parse` (which throws FieldError); errors are prefixed
/// with `origin` (the file).
template <class T, class Parse>
Result<T> parse_json_text(std::string_view text, const std::string& origin, Parse&& parse) {
  nlohmann::json j;
  if (JsonParseError e; !parse_json_named(text, j, e)) {
    if (e.out_of_range) return fail(origin + ": " + e.message());
    return fail(origin + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  }
  try {
    return parse(j);
  } catch (const FieldError& e) {
    return fail(origin + ": " + e.message);
  }
}

/// Reads the whole file (`what` names it in the error when it cannot be opened) and hands
/// the text to `parse_text(text, origin)`.
template <class T, class ParseText>
Result<T> load_json_file(const std::filesystem::path& path, const std::string& what,
                         ParseText&& parse_text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path.string() + ": cannot open the " + what);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_text(text.str(), path.string());
}

}  // namespace tofnav::calib::detail
