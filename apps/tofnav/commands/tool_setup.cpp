#include "commands/tool_setup.hpp"

#include <cstdio>
#include <filesystem>

#include "calib/calibrated_source.hpp"
#include "calib/rig_calibration.hpp"
#include "command.hpp"
#include "drf/marker_geometry_io.hpp"
#include "io/mesh_io.hpp"
#include "sensor/recording.hpp"
#include "sim/embedded_data.hpp"
#include "sim/impactor.hpp"

#include <spdlog/spdlog.h>

namespace tofnav::app {

std::unique_ptr<sensor::FrameSource> open_recording(const std::string& dir,
                                                    const std::string& calibration_file,
                                                    const LiveSourceOptions& live) {
  if (is_live_source(dir)) return open_live_source(dir, calibration_file, live);
  auto recording = sensor::open_source(dir);
  if (!recording) throw CommandError{recording.error()};
  std::unique_ptr<sensor::FrameSource> source = std::move(*recording);
  if (calibration_file.empty()) {
    if (!(source->info().rig.depth.fx > 0)) {
      throw CommandError{dir + ": no depth camera intrinsics (" + source->info().description +
                         "): give --calibration RIG.json"};
    }
    return source;
  }
  auto calibration = calib::load_rig_calibration(calibration_file);
  if (!calibration) throw CommandError{"--calibration: " + calibration.error()};
  auto calibrated = calib::with_calibration(std::move(source), std::move(*calibration));
  if (!calibrated)
    throw CommandError{"--calibration " + calibration_file + ": " + calibrated.error()};
  return std::move(*calibrated);
}

drf::MarkerGeometry built_in_tool(const std::string& name) {
  const std::string file = "markers/" + name + ".json";
  const auto text = sim::embedded_data(file);
  if (!text) throw CommandError{"no built-in marker geometry '" + name + "' (data/" + file + ")"};
  auto g = drf::parse_marker_geometry_json(*text, "built-in data/" + file);
  if (!g) throw CommandError{g.error()};
  return *g;
}

std::vector<drf::MarkerGeometry> load_tools(const std::vector<std::string>& files,
                                            const std::vector<std::string>& defaults) {
  std::vector<drf::MarkerGeometry> tools;
  if (files.empty()) {
    for (const std::string& name : defaults) tools.push_back(built_in_tool(name));
    return tools;
  }
  for (const std::string& file : files) {
    auto g = drf::read_marker_geometry(file);
    if (!g) throw CommandError{g.error()};
    tools.push_back(*g);
  }
  return tools;
}

model::InstrumentMeshOptions instrument_mesh_options(const ModelOptions& options) {
  model::InstrumentMeshOptions o;
  if (!options.units.empty()) {
    o.units = model::parse_units(options.units);
    if (!o.units) throw CommandError{"--model-units: '" + options.units + "' is not mm, m or in"};
  }
  const auto frame = model::parse_frame_mode(options.frame);
  if (!frame) throw CommandError{"--model-frame: '" + options.frame + "' is not auto or file"};
  o.frame = *frame;
  return o;
}

model::InstrumentMesh load_instrument_mesh(const std::string& file,
                                           const model::InstrumentMeshOptions& options) {
  auto mesh = io::read_mesh(file);
  if (!mesh) throw CommandError{mesh.error()};
  auto prepared = model::prepare_instrument_mesh(std::move(*mesh), options);
  if (!prepared) throw CommandError{"model " + file + ": " + prepared.error()};
  for (const std::string& line : prepared->messages()) {
    spdlog::info("model {}: {}", file, line);
  }
  return std::move(*prepared);
}

std::shared_ptr<const pose::Model> load_impactor_model(const std::string& mesh_file,
                                                       const sensor::SourceInfo& info,
                                                       const ModelOptions& options) {
  std::filesystem::path path = mesh_file;
  if (path.empty()) {
    if (auto it = info.models.find("impactor"); it != info.models.end()) path = it->second;
  }
  geometry::Mesh mesh;
  std::string name = "built-in impactor";
  if (!path.empty()) {
    name = path.string();
    mesh = load_instrument_mesh(name, instrument_mesh_options(options)).mesh;
  } else {
    mesh = sim::impactor_mesh();
  }
  auto model = pose::build_model(mesh);
  if (!model) throw CommandError{"impactor model " + name + ": " + model.error()};
  return std::make_shared<const pose::Model>(std::move(*model));
}

}  // namespace tofnav::app
