#pragma once
// What `tofnav navigate` and `tofnav track` both need before their Pipeline: the recording
// (optionally through a rig calibration), the marker tools (built-in geometries or files) and
// the markerless impactor model. Failures throw
// CommandError naming the file and the problem.

#include <memory>
#include <string>
#include <vector>

#include "commands/live_source_options.hpp"
#include "drf/marker_geometry.hpp"
#include "model/instrument_mesh.hpp"
#include "pose/model.hpp"
#include "sensor/frame_source.hpp"

namespace tofnav::app {

/// The recording `dir`; with a rig calibration file (`tofnav calibrate rig | distance`), its
/// rig replaces the recording's and every depth frame is corrected for the ToF distance error.
/// A live source URI (igtl://...) opens that source instead, ended as `live` says.
std::unique_ptr<sensor::FrameSource> open_recording(const std::string& dir,
                                                    const std::string& calibration_file,
                                                    const LiveSourceOptions& live = {});

/// The built-in marker geometry `name` (data/markers/<name>.json).
drf::MarkerGeometry built_in_tool(const std::string& name);

/// The geometries in `files` (marker JSON or Atracsys .ini), or the built-ins `defaults` when
/// there are no files.
std::vector<drf::MarkerGeometry> load_tools(const std::vector<std::string>& files,
                                            const std::vector<std::string>& defaults);

/// How a user's model mesh is taken (`--model-units`, `--model-frame`; see model_option.hpp).
struct ModelOptions {
  std::string units;           ///< mm, m or in; empty: guessed from the size
  std::string frame = "auto";  ///< auto: moved into the frame found about the cup; file: kept
};

/// The options of model::prepare_instrument_mesh from the command line's; throws CommandError
/// on a unit or frame mode it does not know.
model::InstrumentMeshOptions instrument_mesh_options(const ModelOptions& options);

/// The mesh file read and made fit for tracking (model::prepare_instrument_mesh: winding,
/// units, frame); what was done is printed to stderr, one "model FILE: ..." line each.
model::InstrumentMesh load_instrument_mesh(const std::string& file,
                                           const model::InstrumentMeshOptions& options);

/// The impactor model from `mesh_file`, else the source's `impactor` model (both through
/// load_instrument_mesh), else the built-in impactor mesh.
std::shared_ptr<const pose::Model> load_impactor_model(const std::string& mesh_file,
                                                       const sensor::SourceInfo& info,
                                                       const ModelOptions& options = {});

}  // namespace tofnav::app
