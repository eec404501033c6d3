#pragma once
// An instrument mesh as a file gives it, made what the tracker needs: clean triangles, in mm,
// wound outward, in the model frame (cup centre at the origin, +Z along the shaft). Every step
// says what it did (`messages`), so that a model is never changed silently.
//
// The frame: with FrameMode::automatic a mesh whose cup centre or axis is off (beyond
// FrameParams' tolerances) is moved into the model frame found by check_frame, and the poses
// tracked with it are then those of the moved mesh; a mesh whose cup is not found is used as
// the file has it. FrameMode::file keeps the file's frame in any case (a frame set by hand).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "geometry/mesh.hpp"
#include "model/cup_frame.hpp"
#include "model/orientation.hpp"
#include "model/units.hpp"

namespace tofnav::model {

enum class FrameMode { automatic, file };

/// "auto" or "file".
std::optional<FrameMode> parse_frame_mode(std::string_view text);

struct InstrumentMeshOptions {
  std::optional<Units> units;  ///< nullopt: guessed from the size
  FrameMode frame = FrameMode::automatic;
  /// By hand, in the file's coordinates and unit (model check --axis, --cup-centre); a hint
  /// moves the mesh into the frame it sets, whatever `frame` says.
  std::optional<Eigen::Vector3d> axis, cup_centre;
  bool apply_frame = true;  ///< false: the frame is only checked, never moved (model check)
  std::size_t max_faces = 4'000'000;  ///< more triangles are refused (decimate the mesh)
  UnitsParams units_params;
  OrientationParams orientation;
  FrameParams frame_params;
};

struct CleanReport {
  std::size_t faces_in = 0;      ///< triangles in the file
  std::size_t non_finite = 0;    ///< dropped: a vertex with NaN or infinite coordinates
  std::size_t degenerate = 0;    ///< dropped: zero area (a repeated or collinear vertex)
  bool normals_dropped = false;  ///< the file's vertex normals (the winding gives the normals)
};

struct InstrumentMesh {
  geometry::Mesh mesh;  ///< the corrected mesh
  CleanReport clean;
  UnitsChoice units;
  OrientationReport orientation;
  FrameCheck frame;  ///< of the mesh in mm, before it was moved
  bool frame_moved = false;
  bool frame_checked_only = false;  ///< apply_frame was off
  /// What was found and done, one line each ("winding: 412 of 1584 faces reversed ...").
  std::vector<std::string> messages() const;
};

/// Errors (no triangles, an index out of range, too many faces, an implausible size) name the
/// problem and the figures.
Result<InstrumentMesh> prepare_instrument_mesh(geometry::Mesh mesh,
                                               const InstrumentMeshOptions& options = {});

}  // namespace tofnav::model
