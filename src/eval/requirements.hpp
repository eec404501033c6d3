#pragma once
// The two accuracy requirements the thesis tests its prototype against (seed/, abstract and
// chapter 4.4): "as accurate as the existing guidance systems that use marker-based tracking"
// and "visibly more accurate than non-guided (freehand) implantation". Drawn on every error
// plot as reference lines.
//
// The stored thesis text (shared/seed/mobile-optical-tracking-thesis.txt, 609 lines) holds the
// abstract, chapter 1 and the table of contents only: section 4.4 ("Specifying accuracy
// requirements for computer-assisted THR systems", p. 51; TOC line 145), where the figures are
// derived from the literature, is not in it. Searched again on 2026-12-24 for "requirement",
// "accuracy", "clinically", "degree", "mm", "°", "±", "Lewinnek", "safe zone": the only
// statements are the abstract's two requirement sets in words (line 33) and "the tested system
// met the more rigorous set ... only in laboratory conditions" (line 35); no number. The
// numbers below are therefore ASSUMED placeholders of the right order, each with its `source`
// saying so, until the thesis's own figures are entered.

#include <string>
#include <vector>

namespace tofnav::eval {

struct Requirement {
  std::string name;      ///< "marker-based navigation", "freehand"
  double axis_deg = 0;   ///< cup axis (orientation) error bound, degrees
  double centre_mm = 0;  ///< cup centre (position) error bound, mm
  std::string source;    ///< where the figures come from
};

inline std::vector<Requirement> thesis_requirements() {
  return {{"marker-based navigation", 2.0, 2.0,
           "assumed: thesis ch. 4.4 (requirement set 1, as accurate as marker-based guidance); "
           "its figures are not in the stored thesis text"},
          {"freehand", 5.0, 5.0,
           "assumed: thesis ch. 4.4 (requirement set 2, visibly better than freehand "
           "implantation); its figures are not in the stored thesis text"}};
}

}  // namespace tofnav::eval
