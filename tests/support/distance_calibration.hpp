#pragma once
// The ToF distance calibration of a simulated preset as a user makes it (docs/calibration.md):
// two sweeps of the simulator's `calibration` scene (board at 0.6-1.5 x 420 mm and x 800 mm:
// radial 270..1260 mm), the board found in the amplitude image, calib::calibrate_distance.
// Link tofnav::calib, tofnav::sim and nlohmann_json. `make_source` renders a sweep (default:
// sim::make_scene_source).

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/board.hpp"
#include "calib/distance_calibration.hpp"
#include "sim/simulator.hpp"

namespace tofnav::test {

using SweepSource =
    std::function<std::unique_ptr<sensor::FrameSource>(const sim::SceneRequest& request)>;

inline calib::DistanceFit simulated_distance_calibration(const std::string& preset,
                                                         int frames_per_sweep = 30,
                                                         const SweepSource& make_source = {}) {
  std::vector<std::unique_ptr<sensor::FrameSource>> sweeps;
  std::optional<calib::Board> board;
  for (const auto& [distance, seed] : {std::pair{420.0, 11}, std::pair{800.0, 12}}) {
    sim::SceneRequest request;
    request.scene = "calibration";
    request.preset = preset;
    request.distance_mm = distance;
    request.frames = frames_per_sweep;
    request.seed = static_cast<std::uint64_t>(seed);
    request.color = false;
    if (!board) {
      auto scene = sim::build_scene(request);
      if (!scene.ok()) throw std::runtime_error(scene.error());
      const auto meta = nlohmann::json::parse(scene->metadata_json);
      auto b = calib::parse_board(meta.at("board").dump(), "calibration scene metadata");
      if (!b.ok()) throw std::runtime_error(b.error());
      board = *b;
    }
    if (make_source) {
      sweeps.push_back(make_source(request));
      continue;
    }
    auto source = sim::make_scene_source(request);
    if (!source.ok()) throw std::runtime_error(source.error());
    sweeps.push_back(std::move(*source));
  }
  const camera::Rig rig = sweeps.front()->info().rig;
  calib::DistanceTarget target;
  target.board = &*board;
  target.detect.upsample = 0;  // automatic: x2-4 for the low-resolution amplitude images
  std::vector<sensor::FrameSource*> sources;
  for (auto& s : sweeps) sources.push_back(s.get());
  auto fit = calib::calibrate_distance(sources, target, rig.depth, rig.depth_unit_mm);
  if (!fit.ok()) throw std::runtime_error(preset + ": " + fit.error());
  return std::move(*fit);
}

}  // namespace tofnav::test
