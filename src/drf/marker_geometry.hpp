#pragma once
// Marker geometry of a tracked tool or a dynamic reference frame (DRF): the centres of its
// retro-reflective spheres in the tool frame (mm), the sphere diameter and an optional tip.
// A set of tools is usable together only when no measured marker triple could be explained by
// two different tools or two different assignments: check_distinguishable() says so.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/result.hpp"

namespace tofnav::drf {

struct MarkerGeometry {
  std::string name;
  std::string description;
  double sphere_diameter = 11.5;         ///< mm
  std::vector<Eigen::Vector3d> markers;  ///< sphere centres in the tool frame, mm
  std::optional<Eigen::Vector3d> tip;    ///< pointer tip / pivot in the tool frame, mm
  /// The sphere centres lie this far above the top of a flat matte plate (the plane z =
  /// -plate_offset of the tool frame, facing +Z), mm; the tracker then takes the centres'
  /// depth from the plate (plate_fit.hpp). Unset: no usable plate.
  std::optional<double> plate_offset;
  /// The plate extends this far beyond the markers' bounding box in the tool's XY, mm (its
  /// outline, for the plate fits). Unset: only the bounding box is taken as plate.
  std::optional<double> plate_margin;

  double sphere_radius() const { return 0.5 * sphere_diameter; }
  double distance(int a, int b) const { return (markers[a] - markers[b]).norm(); }
};

/// Why `geometry` cannot be tracked (fewer than 3 markers, non-finite or collinear centres,
/// spheres that overlap, non-positive diameter), or ok.
Status validate(const MarkerGeometry& geometry);

struct DistinguishabilityParams {
  /// Two inter-marker distances (within a tool) or two triangles' sorted side lengths (across
  /// tools) closer than this are confusable, mm. Choose it above the matcher's distance
  /// tolerance (MatchParams): 2 mm suits marker centres measured to ~0.5 mm.
  double tolerance = 2.0;
};

/// Ok when every tool's inter-marker distances are pairwise unique beyond the tolerance (so
/// every measured pair names its model pair) and no marker triangle of one tool matches a
/// triangle of another (so three visible markers name their tool). The error names the tools,
/// the markers and the distances.
Status check_distinguishable(std::span<const MarkerGeometry> tools,
                             const DistinguishabilityParams& params = {});

}  // namespace tofnav::drf
