#include "model/units.hpp"

#include <cmath>
#include <cstdio>

namespace tofnav::model {
namespace {

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string range(const UnitsParams& p) {
  return number(p.min_size_mm) + ".." + number(p.max_size_mm) + " mm";
}

bool plausible(double size_mm, const UnitsParams& p) {
  return size_mm >= p.min_size_mm && size_mm <= p.max_size_mm;
}

}  // namespace

std::optional<Units> parse_units(std::string_view text) {
  if (text == "mm") return Units::mm;
  if (text == "m") return Units::m;
  if (text == "in") return Units::in;
  return std::nullopt;
}

std::string_view to_string(Units units) {
  switch (units) {
    case Units::mm:
      return "mm";
    case Units::m:
      return "m";
    case Units::in:
      return "in";
  }
  return "mm";
}

double mm_per_unit(Units units) {
  switch (units) {
    case Units::mm:
      return 1.0;
    case Units::m:
      return 1000.0;
    case Units::in:
      return 25.4;
  }
  return 1.0;
}

Result<UnitsChoice> choose_units(double size_file, std::optional<Units> given,
                                 const UnitsParams& params) {
  if (!(std::isfinite(size_file) && size_file > 0)) {
    return fail("model size " + number(size_file) + ": the model has no extent");
  }
  if (given) {
    const double mm = size_file * mm_per_unit(*given);
    if (!plausible(mm, params)) {
      return fail("model size " + number(mm) + " mm (bounding-box diagonal, " + number(size_file) +
                  " " + std::string(to_string(*given)) + ") is implausible for an instrument (" +
                  range(params) + ")");
    }
    return UnitsChoice{*given, false, size_file, mm};
  }
  for (Units u : {Units::mm, Units::m, Units::in}) {
    const double mm = size_file * mm_per_unit(u);
    if (plausible(mm, params)) return UnitsChoice{u, true, size_file, mm};
  }
  return fail("model size " + number(size_file) +
              " (bounding-box diagonal, in the file's unit) is implausible for an instrument "
              "in mm, m or in (" +
              range(params) + ")");
}

}  // namespace tofnav::model
