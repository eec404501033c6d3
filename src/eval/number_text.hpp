#pragma once
// Numbers and fields as the eval tables and plot data print them: 9 significant digits, so that
// the same results give the same bytes whoever merges them, and the JSON holds the CSV's digits.

#include <cstdio>
#include <string>

namespace tofnav::eval {

/// `v` with 9 significant digits (%.9g).
inline std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

/// `v` rounded to the digits number_text prints.
inline double rounded_number(double v) {
  return std::stod(number_text(v));
}

/// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a newline.
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace tofnav::eval
