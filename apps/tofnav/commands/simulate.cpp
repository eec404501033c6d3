// tofnav simulate --scene lab|occlusion|handheld|thr|phantom|calibration [--preset P]
//                 [--distance MM] [--occlusion F] [--frames N] [--seed S] [--atlas-subject N]
//                 [--artefacts LIST|all|none] -o DIR
// tofnav simulate SCENARIO.json -o DIR
// Renders a simulated ToF + colour recording with ground truth (docs/simulator.md).
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "command.hpp"
#include "progress.hpp"
#include "sim/record.hpp"
#include "sim/simulator.hpp"

namespace tofnav::app::simulate_command {
namespace {

struct Options {
  std::string scenario;
  std::string scene;
  std::string preset = "azure-nfov";
  double distance_mm = 700;
  double occlusion = 0.3;
  int frames = -1;
  std::uint64_t seed = 1;
  int supersampling = 3;
  bool no_noise = false;
  bool no_systematic = false;
  bool no_color = false;
  bool overwrite = false;
  std::string data_dir;
  int atlas_subject = sim::kDefaultAtlasSubject;
  std::string artefacts;  ///< empty: the scenario's, else none
  std::string out;
};

/// The --artefacts list, or nullopt when not given.
std::optional<sim::Artefacts> artefacts(const Options& o) {
  if (o.artefacts.empty()) return std::nullopt;
  auto a = sim::parse_artefacts(o.artefacts);
  if (!a) throw CommandError{"--artefacts: " + a.error()};
  return *a;
}

int run(const Options& o) {
  if (o.scenario.empty() == o.scene.empty()) {
    throw CommandError{"give either --scene NAME or a SCENARIO.json (not both)"};
  }
  std::unique_ptr<sim::SimulatedSource> source;
  const std::optional<sim::Artefacts> chosen = artefacts(o);
  if (!o.scene.empty()) {
    sim::SceneRequest req;
    req.scene = o.scene;
    req.preset = o.preset;
    req.distance_mm = o.distance_mm;
    req.occlusion = o.occlusion;
    req.frames = o.frames > 0                              ? o.frames
                 : o.scene == "thr" || o.scene == "thr-or" ? 560
                 : o.scene == "phantom"                    ? 60
                                                           : 200;
    req.seed = o.seed;
    req.noise = !o.no_noise;
    req.supersampling = o.supersampling;
    req.color = !o.no_color;
    req.data_dir = o.data_dir;
    req.atlas_subject = o.atlas_subject;
    req.artefacts = chosen.value_or(sim::Artefacts{});
    spdlog::debug("simulate: shared data in {}",
                  (req.data_dir.empty() ? sim::default_data_dir() : req.data_dir).string());
    auto scene = sim::build_scene(req);
    if (!scene) throw CommandError{scene.error()};
    sim::RenderOptions options = sim::render_options(req);
    if (o.no_systematic) options.systematic_error = false;
    auto s = sim::make_simulated_source(std::move(*scene), req.preset, options);
    if (!s) throw CommandError{s.error()};
    source = std::move(*s);
  } else {
    auto scenario = sim::load_scenario(o.scenario);
    if (!scenario) throw CommandError{scenario.error()};
    if (o.frames > 0) scenario->scene.frames = o.frames;
    if (o.no_noise) scenario->options.random_noise = scenario->options.systematic_error = false;
    if (o.no_systematic) scenario->options.systematic_error = false;
    if (o.no_color) scenario->options.color = false;
    if (chosen) scenario->options.artefacts = *chosen;
    auto s =
        sim::make_simulated_source(std::move(scenario->scene), scenario->preset, scenario->options);
    if (!s) throw CommandError{s.error()};
    source = std::move(*s);
  }
  sim::RecordOptions ro;
  ro.overwrite = o.overwrite;
  std::shared_ptr<Progress> bar;  // made when the total is known
  ro.progress = [&bar](int done, int total) {
    if (!bar) bar = std::make_shared<Progress>("simulate", total);
    bar->update(done);
  };
  if (auto s = sim::record_simulation(*source, o.out, ro); !s) throw CommandError{s.error()};
  bar.reset();
  spdlog::info("simulate: wrote {} ({})", o.out, source->info().description);
  return 0;
}

const bool registered = register_command(
    {"simulate", "Render a simulated ToF + colour recording with ground truth", 20,
     [](CLI::App& cmd) {
       auto o = std::make_shared<Options>();
       cmd.add_option("SCENARIO", o->scenario, "Scenario JSON file (instead of --scene)");
       cmd.add_option(
           "--scene", o->scene,
           "Built-in scene: lab, occlusion, handheld, thr, thr-or, phantom, calibration");
       cmd.add_option("--preset", o->preset, "Sensor preset: azure-nfov, kinect-v2, pmd-224")
           ->capture_default_str();
       cmd.add_option("--distance", o->distance_mm, "Cup centre to camera, mm (lab, occlusion)")
           ->capture_default_str();
       cmd.add_option("--occlusion", o->occlusion, "Fraction of the impactor hidden (occlusion)")
           ->capture_default_str();
       cmd.add_option("--frames", o->frames,
                      "Frames (default 200; thr and thr-or 560, phantom 60: their whole workflow)");
       cmd.add_option("--seed", o->seed, "Random seed: the same seed gives the same bytes")
           ->capture_default_str();
       cmd.add_option("--supersampling", o->supersampling, "n x n sub-samples per ToF pixel")
           ->capture_default_str();
       cmd.add_flag("--no-noise", o->no_noise, "No random noise and no systematic error");
       cmd.add_flag("--no-systematic-error", o->no_systematic,
                    "No ToF systematic distance error (wiggling, offset, trend); the random "
                    "noise kept");
       cmd.add_flag("--no-color", o->no_color, "No colour images");
       cmd.add_flag("--overwrite", o->overwrite, "Replace an existing recording in DIR");
       cmd.add_option("--data-dir", o->data_dir, "shared/data folder (pelvis atlas)");
       cmd.add_option("--atlas-subject", o->atlas_subject,
                      "Pelvis atlas subject (atlas ID: 2, 3, 4, 5, 6, 8, 9, 10) of the scenes "
                      "with a pelvis (thr, thr-or, handheld, phantom)")
           ->capture_default_str();
       cmd.add_option("--artefacts", o->artefacts,
                      "ToF artefacts: all, none, or a list of multipath,materials,motion,ambient "
                      "(default none; a scenario file's own \"artefacts\" otherwise)");
       cmd.add_option("-o,--out", o->out, "Output recording folder")->required();
       return [o] { return run(*o); };
     }});

}  // namespace
}  // namespace tofnav::app::simulate_command
