#include "sim/record.hpp"

#include <fstream>

#include <nlohmann/json.hpp>

#if __has_include("sensor/recording.hpp")
#define TOFNAV_SIM_HAVE_WRITER 1
#include "io/mesh_io.hpp"
#include "sensor/recording.hpp"
#endif

namespace tofnav::sim {

Status record_simulation(SimulatedSource& source, const std::filesystem::path& dir,
                         const RecordOptions& options) {
#ifndef TOFNAV_SIM_HAVE_WRITER
  (void)source, (void)options;
  return fail(dir.string() + ": this build has no recording writer (sensor module)");
#else
  const Scene& scene = source.scene();
  sensor::SourceInfo info = source.info();
  std::error_code ec;
  std::filesystem::create_directories(dir / "models", ec);
  if (ec) return fail((dir / "models").string() + ": cannot create: " + ec.message());
  nlohmann::json objects = nlohmann::json::array();
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const std::filesystem::path model = dir / "models" / (o.name + ".ply");
    if (auto s = io::write_ply(model, o.merged_mesh()); !s) return s;
    info.models[o.name] = model;
    objects.push_back({{"name", o.name},
                       {"mask_id", static_cast<int>(i) + 1},
                       {"occluder", o.occluder},
                       {"symmetric_about_z", o.symmetric_about_z},
                       {"model", "models/" + o.name + ".ply"}});
  }
  sensor::RecordingWriterOptions wo;
  wo.generator = options.generator;
  wo.seed = source.options().seed;
  wo.overwrite = options.overwrite;
  auto writer = sensor::RecordingWriter::create(dir, info, wo);
  if (!writer) return writer.take_error();
  const int total = scene.frames;
  nlohmann::json phases = nlohmann::json::array();
  int done = 0;
  while (auto next = source.next()) {
    if (!*next) return next->take_error();
    const sensor::Frame& frame = next->value();
    phases.push_back(source.phase(frame.index));
    if (auto s = writer->write(frame); !s) return s;
    ++done;
    if (options.progress) options.progress(done, total);
  }
  if (auto s = writer->finish(); !s) return s;

  nlohmann::json sim;
  sim["format"] = "tofnav-simulation";
  sim["version"] = 1;
  sim["scene"] = scene.name;
  sim["preset"] = source.preset().name;
  sim["seed"] = source.options().seed;
  sim["random_noise"] = source.options().random_noise;
  sim["systematic_error"] = source.options().systematic_error;
  sim["supersampling"] = source.options().supersampling;
  sim["adaptive_supersampling"] = source.options().adaptive_supersampling;
  sim["fps"] = scene.fps;
  sim["frames"] = total;
  sim["objects"] = objects;
  sim["frame_phases"] = phases;
  sim["metadata"] = scene.metadata_json.empty() ? nlohmann::json::object()
                                                : nlohmann::json::parse(scene.metadata_json);
  const std::filesystem::path path = dir / "simulation.json";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << sim.dump(2) << "\n";
  if (!out) return fail(path.string() + ": cannot write");
  return ok_status();
#endif
}

}  // namespace tofnav::sim
