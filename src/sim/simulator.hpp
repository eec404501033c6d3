#pragma once
// The simulator's in-process API (stable: other modules' tests use it).
//
//   sim::SceneRequest request;              // lab scene, azure-nfov, 700 mm, 200 frames
//   request.scene = "occlusion";
//   auto source = sim::make_scene_source(request);   // a sensor::FrameSource
//   while (auto frame = (*source)->next()) { ... frame->value().truth->objects["impactor"] ... }
//
// Every frame carries sensor::FrameTruth: each object's pose in the depth camera frame
// (object -> camera, mm), its visible fraction (pixels where its surface is first on the
// pixel's centre ray / pixels it would cover with no other object), and the 8-bit mask
// (values in SourceInfo::mask_ids). Object names: "impactor", "drf" (pelvic), "femoral_drf",
// "pointer", "pelvis", "hand", "table", "clamp", "drape", ...
// The same seed gives the same bytes whatever the number of threads.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "geometry/mesh.hpp"
#include "sensor/frame_source.hpp"
#include "sim/drf_knock.hpp"
#include "sim/impactor.hpp"
#include "sim/pelvis.hpp"
#include "sim/renderer.hpp"
#include "sim/scene.hpp"
#include "sim/tof_preset.hpp"

namespace tofnav::sim {

struct SceneRequest {
  std::string scene = "lab";          ///< lab | occlusion | handheld | thr | registered others
  std::string preset = "azure-nfov";  ///< azure-nfov | kinect-v2 | pmd-224
  double distance_mm = 700;           ///< cup centre -> camera (lab, occlusion)
  double occlusion = 0.3;             ///< fraction of the impactor hidden (occlusion scene)
  int frames = 200;
  std::uint64_t seed = 1;
  bool noise = true;  ///< false: no random noise and no systematic error
  int supersampling = 3;
  bool color = true;
  Artefacts artefacts;  ///< ToF artefacts to add (default none: the clean sensor model)
  /// The DRF knocked on the bone mid-scene (scenes with a "drf": thr, handheld); none = as built.
  std::optional<DrfKnock> drf_knock;
  /// Folder of the shared real data (pelvis atlas); empty = default_data_dir().
  std::filesystem::path data_dir;
  /// The pelvis atlas subject of the scenes with a pelvis (thr, thr-or, handheld, phantom):
  /// atlas ID, 2 = the scenes as they were before this choice existed.
  int atlas_subject = kDefaultAtlasSubject;
};

/// Render options of a request (noise on/off maps to random noise and systematic error).
RenderOptions render_options(const SceneRequest& request);

/// The built-in scene `request.scene` (lab, occlusion, handheld, thr, ...).
Result<Scene> build_scene(const SceneRequest& request);
std::vector<std::string> scene_names();

/// The simulator's frame source: renders frame by frame, and tells what a FrameSource cannot
/// (the scene, the workflow phase of a frame, the scenario's metadata JSON).
class SimulatedSource final : public sensor::FrameSource {
 public:
  SimulatedSource(Renderer renderer, std::string description);
  const sensor::SourceInfo& info() const override { return info_; }
  std::optional<Result<sensor::Frame>> next() override;

  const Scene& scene() const { return renderer_.scene(); }
  const ToFPreset& preset() const { return renderer_.preset(); }
  const RenderOptions& options() const { return renderer_.options(); }
  /// Workflow phase at frame `index` ("" when the scene has none).
  std::string phase(int index) const { return scene().phase_at(scene().t_ms(index)); }
  /// Extra truth of the scene as a JSON object text (thr: landmarks, side, target), or "".
  const std::string& metadata_json() const { return scene().metadata_json; }
  /// Renders frame `index` directly (random access; does not move next()).
  RenderedFrame render(int index) { return renderer_.render(index); }
  /// The sensor frame `index` as next() gives it (random access; does not move next()).
  sensor::Frame frame(int index) { return renderer_.frame(index); }

 private:
  Renderer renderer_;
  sensor::SourceInfo info_;
  int index_ = 0;
};

/// A frame source that renders the scene frame by frame.
Result<std::unique_ptr<sensor::FrameSource>> make_scene_source(const SceneRequest& request);
/// The same with the simulator's own interface.
Result<std::unique_ptr<SimulatedSource>> make_simulated_source(const SceneRequest& request);
Result<std::unique_ptr<SimulatedSource>> make_simulated_source(Scene scene,
                                                               const std::string& preset,
                                                               const RenderOptions& options);
/// The same for an explicit scene (e.g. from load_scenario).
Result<std::unique_ptr<sensor::FrameSource>> make_source(Scene scene, const std::string& preset,
                                                         const RenderOptions& options);

/// A scenario file: a custom scene in the same vocabulary plus its preset and render options.
struct Scenario {
  Scene scene;
  std::string preset = "azure-nfov";
  RenderOptions options;
};
/// Reads and validates a scenario JSON file (errors name the file, JSON path and problem).
Result<Scenario> load_scenario(const std::filesystem::path& path);
Result<Scenario> parse_scenario(std::string_view json_text, const std::filesystem::path& origin);

/// The shared data folder used for the pelvis atlas (see SceneRequest::data_dir): beside an
/// installed binary (<prefix>/share/tofnav/data, as `cmake --install` puts it), else the one the
/// build was configured with (TOFNAV_DATA_DIR).
std::filesystem::path default_data_dir();

}  // namespace tofnav::sim
