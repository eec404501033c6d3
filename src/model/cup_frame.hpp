#pragma once
// The model frame of a cup impactor, found from its shape: the cup centre (the centre of the
// sphere fitted to the cup's surface) at the origin, +Z along the shaft (from the cup towards
// the far end), the instrument symmetric about Z. The axis is the distinct principal axis of
// the surface's second moments (exact per triangle), the cup the end of it where a sphere
// (RANSAC, then least squares on the vertices on it) holds the most surface.

#include <cstdint>
#include <optional>

#include <Eigen/Geometry>

#include "geometry/mesh.hpp"
#include "geometry/shape_fit.hpp"

namespace tofnav::model {

struct FrameParams {
  double end_share = 0.25;  ///< the cup is sought within this share of the length of an end
  double sphere_threshold_mm = 0.3;  ///< inlier distance of the cup sphere
  double min_cup_radius_mm = 10;     ///< cup sphere radius bounds
  double max_cup_radius_mm = 60;
  int samples = 20000;                  ///< surface samples (area-weighted) searched for the cup
  double min_cup_share = 0.02;          ///< the cup holds at least this share of the samples
  int sectors = 16;                     ///< symmetry: azimuth sectors of the outline
  double slice_mm = 2;                  ///< symmetry: axial slices of the outline
  double symmetric_tolerance_mm = 0.5;  ///< outline variation (95th pct.) still symmetric
  double centre_tolerance_mm = 0.05;    ///< a frame within these is left as it is
  double axis_tolerance_deg = 0.05;
  std::uint64_t seed = 11;
};

/// Set by hand instead of found (mesh coordinates, mm; the axis from the cup to the shaft).
struct FrameHints {
  std::optional<Eigen::Vector3d> axis;
  std::optional<Eigen::Vector3d> cup_centre;
};

struct FrameCheck {
  bool cup_found = false;  ///< a cup sphere was fitted
  geometry::Sphere cup;    ///< mesh frame, mm
  double cup_rms_mm = 0;
  int cup_vertices = 0;                              ///< vertices on the fitted sphere
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< the cup centre used (found or given)
  bool centre_given = false, axis_given = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, mesh frame
  double axis_angle_deg = 0;                        ///< between the axis and +Z
  double centre_offset_mm = 0;                      ///< |centre|
  double centre_off_axis_mm = 0;  ///< centre from the axis line through the surface centroid
  double length_mm = 0;           ///< extent along the axis
  double asymmetry_mm = -1;       ///< outline variation about the axis; -1: not measured
  bool symmetric = false;
  bool frame_known = false;  ///< a centre was found or given
  bool frame_ok = false;     ///< frame_known and within the tolerances
  /// Mesh -> model frame: centre to the origin, the axis onto +Z (the smallest rotation), then
  /// the spin about Z that puts the first vertex off the axis on +X (reproducible).
  Eigen::Isometry3d mesh_to_model = Eigen::Isometry3d::Identity();
};

/// The mesh must be clean (valid indices, finite vertices) and in mm.
FrameCheck check_frame(const geometry::Mesh& mesh, const FrameHints& hints = {},
                       const FrameParams& params = {});

/// Applies `transform` to the vertices (and rotates the normals).
void transform_mesh(geometry::Mesh& mesh, const Eigen::Isometry3d& transform);

}  // namespace tofnav::model
