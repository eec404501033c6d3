#pragma once
// JSON text to nlohmann::json with errors that name the field: a number out of double's range
// (1e999) or any syntax error is reported with the path of the value being read
// ("frames[3].t_ms") and its byte, instead of escaping as nlohmann's out_of_range exception.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace tofnav {

struct JsonParseError {
  std::size_t byte = 0;       ///< 1-based offset of the offending token
  std::string field;          ///< path of the value being read ("frames[3].t_ms"); empty at the top
  std::string problem;        ///< e.g. "number 1e999 is out of range"
  bool out_of_range = false;  ///< a number no double holds (else a syntax error)
  /// "field F: problem (byte B)" for a number out of range, "byte B: problem" for syntax.
  std::string message() const {
    if (field.empty() || !out_of_range) return "byte " + std::to_string(byte) + ": " + problem;
    return "field " + field + ": " + problem + " (byte " + std::to_string(byte) + ")";
  }
};

namespace detail {

// The DOM builder of nlohmann::json::parse, with the path of the current value kept beside it.
template <class Json>
class NamedSax {
 public:
  explicit NamedSax(Json& root) : dom_(root, false) {}
  using Int = typename Json::number_integer_t;
  using Uint = typename Json::number_unsigned_t;
  using Float = typename Json::number_float_t;
  using String = typename Json::string_t;

  bool null() { return value(), dom_.null(); }
  bool boolean(bool v) { return value(), dom_.boolean(v); }
  bool number_integer(Int v) { return value(), dom_.number_integer(v); }
  bool number_unsigned(Uint v) { return value(), dom_.number_unsigned(v); }
  bool number_float(Float v, const String& s) { return value(), dom_.number_float(v, s); }
  bool string(String& v) { return value(), dom_.string(v); }
  bool binary(typename Json::binary_t& v) { return value(), dom_.binary(v); }
  bool start_object(std::size_t n) {
    value();
    levels_.push_back({false, 0, {}});
    return dom_.start_object(n);
  }
  bool key(String& k) {
    levels_.back().key = k;
    return dom_.key(k);
  }
  bool end_object() {
    levels_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    value();
    levels_.push_back({true, 0, {}});
    return dom_.start_array(n);
  }
  bool end_array() {
    levels_.pop_back();
    return dom_.end_array();
  }
  bool parse_error(std::size_t byte, const std::string& token, const nlohmann::json::exception& e) {
    error_.byte = byte;
    error_.field = path(true);
    std::string what = e.what();
    if (const auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
    error_.out_of_range = e.id == 406;
    if (error_.out_of_range) what = "number " + token + " is out of range";
    error_.problem = what;
    failed_ = true;
    return false;
  }
  bool failed() const { return failed_; }
  const JsonParseError& error() const { return error_; }

 private:
  struct Level {
    bool array;
    std::size_t count;  // values seen in an array
    std::string key;    // last key seen in an object
  };
  void value() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().count;
  }
  // The path of the value being read; `pending`: an array's next element (not yet started).
  std::string path(bool pending) const {
    std::string out;
    for (std::size_t i = 0; i < levels_.size(); ++i) {
      const Level& l = levels_[i];
      const bool last = i + 1 == levels_.size();
      if (l.array) {
        const std::size_t at = last && pending ? l.count : (l.count ? l.count - 1 : 0);
        out += "[" + std::to_string(at) + "]";
      } else if (!l.key.empty()) {
        out += (out.empty() ? "" : ".") + l.key;
      }
    }
    return out;
  }
  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  std::vector<Level> levels_;
  JsonParseError error_;
  bool failed_ = false;
};

}  // namespace detail

/// Parses `text` into `out`; false with `error` filled when it is not valid JSON or holds a
/// number no double can hold.
template <class Json = nlohmann::json>
bool parse_json_named(std::string_view text, Json& out, JsonParseError& error) {
  Json root;
  detail::NamedSax<Json> sax(root);
  const bool ok = Json::sax_parse(text.begin(), text.end(), &sax);
  if (!ok || sax.failed()) {
    error = sax.error();
    if (error.problem.empty()) error.problem = "invalid JSON";
    return false;
  }
  out = std::move(root);
  return true;
}

}  // namespace tofnav
