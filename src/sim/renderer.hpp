#pragma once
// Renders a Scene through a ToF preset, frame by frame: ToF depth and amplitude (supersampled,
// phasor-mixed, noisy), the colour image, and the ground truth (poses, visible fraction, masks).
// Deterministic: every random number is a hash of (seed, frame, pixel, stream).

#include <map>
#include <memory>
#include <string>

#include "camera/cloud.hpp"
#include "sensor/frame.hpp"
#include "sim/artefacts.hpp"
#include "sim/multipath.hpp"
#include "sim/raycaster.hpp"
#include "sim/scene.hpp"
#include "sim/tof_model.hpp"
#include "sim/tof_preset.hpp"

namespace tofnav::sim {

struct RenderOptions {
  int supersampling = 3;  ///< n x n sub-samples per ToF pixel (1..8)
  /// Adaptive supersampling (odd n >= 3): the centre ray of every pixel is cast first, and the
  /// n x n sub-samples only where the 3 x 3 centre rays around a pixel see a depth edge, an
  /// object or part boundary, a hit/miss boundary, a curved or grazing surface (second
  /// difference of the distances > adaptive_curvature x the pixel footprint), a checker
  /// print's edge or a retro-reflector (its amplitude blooms into mixed pixels). Elsewhere the
  /// pixel takes the centre's distance and the tent-filtered amplitude of the 3 x 3 centres.
  /// Off (or even n): every pixel gets all n x n sub-samples.
  bool adaptive_supersampling = true;
  double adaptive_curvature = 0.125;
  bool random_noise = true;      ///< amplitude-dependent depth noise, amplitude and colour noise
  bool systematic_error = true;  ///< wiggling + trend
  bool color = true;             ///< render the colour image
  bool truth = true;             ///< poses, visible fractions, masks
  std::uint64_t seed = 1;
  /// Which ToF artefacts to add (`tofnav simulate --artefacts`); none = the clean model.
  Artefacts artefacts;
  MultipathParams multipath;  ///< sampling of the multipath artefact
  /// ToF pixels to render, inclusive (x0, y0, x1, y1); empty (the default) = all. Pixels
  /// outside are invalid. For tests that look at a patch only.
  Eigen::AlignedBox2i roi;
};

/// The ToF measurement before quantisation (what the tests check against analytic truth).
struct ToFImage {
  ImageF depth_mm;   ///< z along the optical axis, mm; NaN = invalid
  ImageF amplitude;  ///< measured amplitude (|phasor sum| / samples), not clipped
  ImageF light;      ///< received light (sum of amplitudes / samples), for saturation
  Image8 mask;       ///< object index + 1 of the first surface on the centre sub-sample ray
  /// Rays cast for the pixel's measurement: n x n (supersampled), 1 (adaptive: centre ray
  /// only), 0 (outside the ROI).
  Image8 samples;
};

/// Each pixel's returns mixed (before noise): what the artefacts change.
struct MixedImage {
  int width = 0;
  std::vector<MixedPixel> pixels;
  std::vector<float> albedo;  ///< mean albedo over the pixel's sub-samples (ambient light)
  /// The pixel's return per unit irradiance (1/mm^2) reflected diffusely: the vignetted
  /// amplitude of its sub-samples' mean diffuse albedo. A retro-reflector sends light from
  /// another surface back to that surface, so its sub-samples add none (multipath.hpp).
  std::vector<float> indirect_gain;
  /// With multipath: the albedo-weighted mean normal of those sub-samples (world, towards the
  /// camera), which the multipath estimate depends on.
  std::vector<Eigen::Vector3f> normal;
};

struct RenderedFrame {
  ToFImage tof;
  ImageRgb color;
  sensor::FrameTruth truth;  ///< mask = tof.mask
  std::string phase;         ///< workflow phase at this frame, "" if none
};

class Renderer {
 public:
  Renderer(Scene scene, ToFPreset preset, RenderOptions options);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  const Scene& scene() const { return scene_; }
  const ToFPreset& preset() const { return model_.preset(); }
  const ToFModel& model() const { return model_; }
  const RenderOptions& options() const { return options_; }
  camera::Rig rig() const { return model_.preset().rig(); }
  /// Mask value -> object name (value = object index + 1).
  std::map<int, std::string> mask_ids() const;

  RenderedFrame render(int frame);
  /// A sensor frame: depth quantised to the preset's unit (0 = invalid), amplitude clipped to
  /// 16 bits, colour, truth.
  sensor::Frame frame(int frame);
  /// Quantises a rendered ToF image into raw depth / amplitude as a sensor delivers them.
  DepthImage quantize_depth(const ImageF& depth_mm) const;
  static Image16 quantize_amplitude(const ImageF& amplitude);

 private:
  Eigen::AlignedBox2i roi() const;
  void render_tof(int frame, const SceneState& state, ToFImage& out) const;
  /// The clean model's mixed returns; writes out.mask and out.samples.
  MixedImage mix_tof(const SceneState& state, ToFImage& out) const;
  /// Noise, systematic error, ambient light, validity (renderer.cpp).
  void emit_tof(int frame, const MixedImage& mixed, ToFImage& out) const;
  // The multipath and motion artefacts (renderer_artefacts.cpp).
  IndirectField estimate_indirect(const SceneState& state) const;
  /// Multipath on every pixel of the ROI but those `skip` flags (row-major, 1 = left alone).
  void add_indirect(const IndirectField& indirect, const Image8& mask, MixedImage& mixed,
                    const std::vector<std::uint8_t>* skip = nullptr) const;
  /// The scene at each raw capture of the frame; a pose equal to the frame's but for rounding
  /// (a held key) is the frame's.
  std::vector<SceneState> capture_states(int frame, const SceneState& at_frame) const;
  bool moves_during_frame(const std::vector<SceneState>& captures,
                          const SceneState& at_frame) const;
  /// Pixels the moving objects can cover during the frame's captures (tiles touched by their
  /// triangles at every capture and at the frame, grown 2 px; sim/motion_cover.hpp) as
  /// disjoint rectangles; the whole ROI if the camera moves or an object reaches round it.
  std::vector<Eigen::AlignedBox2i> moving_boxes(const std::vector<SceneState>& captures,
                                                const SceneState& at_frame) const;
  /// Depth from the raw captures; pixels outside the moving boxes see the frame's returns.
  MixedImage mix_captures(const std::vector<SceneState>& captures, const SceneState& at_frame,
                          ToFImage& out, const IndirectField* indirect,
                          const MixedImage& at_frame_returns) const;

  Scene scene_;
  ToFModel model_;
  RenderOptions options_;
  std::unique_ptr<Raycaster> raycaster_;
  camera::RayTable color_rays_;
};

}  // namespace tofnav::sim
