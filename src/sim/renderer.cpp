#include "sim/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sim/color_render.hpp"
#include "sim/rng.hpp"
#include "sim/tof_mixer.hpp"
#include "sim/visibility.hpp"

namespace tofnav::sim {

Renderer::Renderer(Scene scene, ToFPreset preset, RenderOptions options)
    : scene_(std::move(scene)), model_(preset), options_(options) {
  if (options_.supersampling < 1 || options_.supersampling > 8) {
    throw std::invalid_argument("supersampling must be 1..8");
  }
  if (scene_.objects.size() > 254) throw std::invalid_argument("at most 254 objects (8-bit masks)");
  raycaster_ = std::make_unique<Raycaster>(scene_);
  if (options_.color) color_rays_ = camera::RayTable(preset.color);
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

std::map<int, std::string> Renderer::mask_ids() const {
  std::map<int, std::string> ids;
  for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
    ids[static_cast<int>(i) + 1] = scene_.objects[i].name;
  }
  return ids;
}

Eigen::AlignedBox2i Renderer::roi() const {
  const camera::PinholeCamera& cam = model_.preset().depth;
  Eigen::AlignedBox2i roi(Eigen::Vector2i(0, 0), Eigen::Vector2i(cam.width - 1, cam.height - 1));
  if (!options_.roi.isEmpty()) roi = roi.intersection(options_.roi);
  return roi;
}

void Renderer::render_tof(int frame, const SceneState& state, ToFImage& out) const {
  const camera::PinholeCamera& cam = model_.preset().depth;
  const int w = cam.width, h = cam.height;
  out.depth_mm = ImageF(w, h, std::numeric_limits<float>::quiet_NaN());
  out.amplitude = ImageF(w, h, 0.f);
  out.light = ImageF(w, h, 0.f);
  out.mask = Image8(w, h, 0);
  out.samples = Image8(w, h, 0);
  if (roi().isEmpty()) return;
  MixedImage mixed = mix_tof(state, out);
  const Artefacts& a = options_.artefacts;
  if (a.multipath || a.motion) {
    IndirectField indirect;
    if (a.multipath) indirect = estimate_indirect(state);
    std::vector<SceneState> captures;
    if (a.motion) captures = capture_states(frame, state);
    if (a.motion && moves_during_frame(captures, state)) {
      mixed = mix_captures(captures, state, out, a.multipath ? &indirect : nullptr, mixed);
    } else if (a.multipath) {
      add_indirect(indirect, out.mask, mixed);
    }
  }
  emit_tof(frame, mixed, out);
}

MixedImage Renderer::mix_tof(const SceneState& state, ToFImage& out) const {
  return mix_returns(model_, *raycaster_, options_, state, roi(), out);
}

void Renderer::emit_tof(int frame, const MixedImage& mixed, ToFImage& out) const {
  const camera::PinholeCamera& cam = model_.preset().depth;
  const int w = cam.width;
  const std::uint64_t seed = options_.seed;
  const auto f = static_cast<std::uint64_t>(frame);
  const bool ambient = options_.artefacts.ambient && scene_.ambient.irradiance_w_m2 > 0;
  const Eigen::AlignedBox2i roi = this->roi();
  tbb::parallel_for(
      tbb::blocked_range<int>(roi.min().y(), roi.max().y() + 1, 8),
      [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
          for (int x = roi.min().x(); x <= roi.max().x(); ++x) {
            const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + x;
            MixedPixel px = mixed.pixels[i];
            if (!px.hit) continue;
            const double ray_length = pixel_ray(cam, x, y).norm();
            const auto pixel = static_cast<std::uint64_t>(i);
            // Ambient light adds unmodulated light: shot noise and saturation, no phase.
            double noise_scale = 1.0;
            if (ambient) {
              const double b =
                  model_.vignetting(1.0 / ray_length) *
                  model_.ambient_light(mixed.albedo[i], scene_.ambient.irradiance_w_m2);
              noise_scale = model_.ambient_noise_factor(px.light, b);
              px.light += b;
            }
            double radial = px.radial_mm;
            if (options_.systematic_error) radial += model_.systematic_error_mm(radial);
            double amplitude = px.amplitude;
            if (options_.random_noise) {
              const double sd = model_.noise_sd_mm(px.amplitude) * noise_scale;
              radial +=
                  sd * gaussian(seed, f, pixel, static_cast<std::uint64_t>(Stream::depth_noise));
              // Amplitude noise: assumed 1 % plus one count (shot and read noise).
              amplitude +=
                  (0.01 * amplitude + 1.0) * noise_scale *
                  gaussian_fast(counter_hash(seed, f, pixel,
                                             static_cast<std::uint64_t>(Stream::amplitude_noise)));
            }
            const double z = radial / ray_length;
            out.amplitude(x, y) = static_cast<float>(std::max(amplitude, 0.0));
            out.light(x, y) = static_cast<float>(px.light);
            if (model_.valid(px, z)) out.depth_mm(x, y) = static_cast<float>(z);
          }
        }
      });
}

RenderedFrame Renderer::render(int frame) {
  RenderedFrame out;
  const double t = scene_.t_ms(frame);
  const SceneState state = scene_state(scene_, t, options_.seed);
  raycaster_->set_state(state);
  render_tof(frame, state, out.tof);
  out.phase = scene_.phase_at(t);
  if (options_.color) {
    out.color = render_color(*raycaster_, scene_, state, model_.preset(), color_rays_,
                             options_.random_noise, options_.seed, frame);
  }
  if (options_.truth) {
    const Eigen::Isometry3d world_to_camera = state.camera_to_world.inverse();
    const int n = options_.supersampling;
    const double sub_px = (n / 2 + 0.5) / n - 0.5;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      const SceneObject& o = scene_.objects[i];
      if (!o.in_truth) continue;
      sensor::ObjectTruth truth;
      truth.to_camera = world_to_camera * state.object_to_world[i];
      const Visibility vis =
          measure_visibility(*raycaster_, model_.preset().depth, state.camera_to_world,
                             static_cast<int>(i), sub_px, 1, &out.tof.mask);
      truth.visible_fraction = vis.fraction();
      out.truth.objects[o.name] = truth;
    }
    out.truth.mask = out.tof.mask;
  }
  return out;
}

DepthImage Renderer::quantize_depth(const ImageF& depth_mm) const {
  DepthImage out(depth_mm.width, depth_mm.height, 0);
  const double unit = model_.preset().depth_unit_mm;
  for (std::size_t i = 0; i < depth_mm.pixels.size(); ++i) {
    const float z = depth_mm.pixels[i];
    if (!(z > 0)) continue;
    const double q = std::round(z / unit);
    out.pixels[i] = static_cast<std::uint16_t>(std::clamp(q, 0.0, 65535.0));
  }
  return out;
}

Image16 Renderer::quantize_amplitude(const ImageF& amplitude) {
  Image16 out(amplitude.width, amplitude.height, 0);
  for (std::size_t i = 0; i < amplitude.pixels.size(); ++i) {
    out.pixels[i] = static_cast<std::uint16_t>(
        std::clamp(std::round(static_cast<double>(amplitude.pixels[i])), 0.0, 65535.0));
  }
  return out;
}

sensor::Frame Renderer::frame(int index) {
  RenderedFrame r = render(index);
  sensor::Frame f;
  f.index = index;
  f.t_ms = scene_.t_ms(index);
  f.depth = quantize_depth(r.tof.depth_mm);
  f.amplitude = quantize_amplitude(r.tof.amplitude);
  f.color = std::move(r.color);
  if (options_.truth) f.truth = std::move(r.truth);
  return f;
}

}  // namespace tofnav::sim
