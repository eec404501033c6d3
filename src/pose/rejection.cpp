#include "pose/rejection.hpp"

namespace tofnav::pose {

std::string_view to_string(Rejection r) {
  switch (r) {
    case Rejection::none:
      return "";
    case Rejection::in_view:
      return "in view";
    case Rejection::inliers:
      return "inliers";
    case Rejection::support:
      return "support";
    case Rejection::violation:
      return "violation";
    case Rejection::raw_violation:
      return "raw violation";
    case Rejection::contour:
      return "contour";
    case Rejection::contour_points:
      return "contour points";
    case Rejection::normal_spread:
      return "normal spread";
    case Rejection::depth:
      return "depth";
    case Rejection::rms:
      return "rms";
    case Rejection::misaligned:
      return "misaligned";
    case Rejection::score:
      return "score";
    case Rejection::anchor:
      return "anchor";
    case Rejection::flip:
      return "flip";
    case Rejection::no_flip_evidence:
      return "no flip evidence";
    case Rejection::track_step:
      return "track step";
  }
  return "unknown";
}

}  // namespace tofnav::pose
