#pragma once
// The length unit of an instrument model: given (--model-units) or guessed from its size, and
// refused when the size in millimetres is not an instrument's.

#include <optional>
#include <string>
#include <string_view>

#include "core/result.hpp"

namespace tofnav::model {

enum class Units { mm, m, in };

/// "mm", "m" or "in"; nothing else.
std::optional<Units> parse_units(std::string_view text);
std::string_view to_string(Units units);
double mm_per_unit(Units units);

struct UnitsParams {
  /// Bounding-box diagonal of a plausible instrument, mm (a trial cup to a long impactor).
  double min_size_mm = 20;
  double max_size_mm = 1500;
};

struct UnitsChoice {
  Units units = Units::mm;
  bool guessed = false;  ///< chosen from the size, not given
  double size_file = 0;  ///< bounding-box diagonal in the file's unit
  double size_mm = 0;    ///< the same in mm
};

/// `given` when set (refused when the size it gives is implausible); else the first of mm, m,
/// in that makes the size plausible. Errors name the size and the plausible range.
Result<UnitsChoice> choose_units(double size_file, std::optional<Units> given,
                                 const UnitsParams& params = {});

}  // namespace tofnav::model
