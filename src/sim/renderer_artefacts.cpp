// The renderer's multipath and motion artefacts: the mixed returns of the clean model turned
// into the phases of each modulation frequency, disturbed, and unwrapped as the sensor does.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sim/motion_cover.hpp"
#include "sim/phase_unwrap.hpp"
#include "sim/renderer.hpp"
#include "sim/tof_mixer.hpp"

namespace tofnav::sim {
namespace {

// The unwrapping's search interval: radial distances up to this times the preset's max range.
constexpr double kSearchRange = 1.5;
// Tiles of the motion artefact's cover mask, px.
constexpr int kCoverTilePx = 16;

// Phase and amplitude of a direct return (radial r, amplitude a) with the indirect ratio R at
// frequency k: a exp(j k r) (1 + R).
FrequencyPhase disturbed(double k, double radial, double amplitude, std::complex<double> ratio) {
  const std::complex<double> total = std::polar(amplitude, k * radial) * (1.0 + ratio);
  return {k, wrap_2pi(std::arg(total)), std::abs(total)};
}

std::size_t pixel_index(const MixedImage& m, int x, int y) {
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(m.width) +
         static_cast<std::size_t>(x);
}

// The indirect ratio R of pixel i on `object` (multipath.hpp).
IndirectRatio pixel_ratio(const IndirectField& indirect, const MixedImage& m, int x, int y,
                          int object) {
  const std::size_t i = pixel_index(m, x, y);
  return IndirectField::ratio(indirect.at(x, y, object, m.normal[i]), m.indirect_gain[i],
                              m.pixels[i].amplitude);
}

}  // namespace

IndirectField Renderer::estimate_indirect(const SceneState& state) const {
  IndirectField::Request q;
  q.raycaster = raycaster_.get();
  q.camera = &model_.preset().depth;
  q.camera_to_world = state.camera_to_world;
  q.roi = roi();
  q.k_per_mm = model_.wavenumbers_per_mm();
  q.material_optics = options_.artefacts.materials;
  q.params = options_.multipath;
  q.seed = options_.seed;
  return IndirectField::estimate(q);
}

void Renderer::add_indirect(const IndirectField& indirect, const Image8& mask, MixedImage& mixed,
                            const std::vector<std::uint8_t>* skip) const {
  const std::vector<double>& k = model_.wavenumbers_per_mm();
  const int nf = static_cast<int>(k.size());
  const double max_mm = kSearchRange * model_.preset().max_range_mm;
  const Eigen::AlignedBox2i box = roi();
  tbb::parallel_for(
      tbb::blocked_range<int>(box.min().y(), box.max().y() + 1, 8),
      [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
          for (int x = box.min().x(); x <= box.max().x(); ++x) {
            const std::size_t i = pixel_index(mixed, x, y);
            MixedPixel& px = mixed.pixels[i];
            if (!px.hit || mask(x, y) == 0 || (skip && (*skip)[i])) continue;
            const IndirectRatio r = pixel_ratio(indirect, mixed, x, y, mask(x, y) - 1);
            if (r.light <= 0) continue;
            FrequencyPhase phases[kMaxFrequencies];
            double amplitude = 0;
            for (int f = 0; f < nf; ++f) {
              phases[f] = disturbed(k[static_cast<std::size_t>(f)], px.radial_mm, px.amplitude,
                                    r.phasor[static_cast<std::size_t>(f)]);
              amplitude += phases[f].amplitude / nf;
            }
            px.radial_mm = unwrap_distance(phases, nf, max_mm, px.radial_mm);
            px.amplitude = amplitude;
            px.light *= 1.0 + r.light;
          }
        }
      });
}

namespace {

// Mid-integration time (ms) of raw capture c of a frame at t_ms: the captures one after another,
// centred on the frame's time (the truth's time).
double capture_time_ms(const ToFPreset& p, double t_ms, int c) {
  return t_ms + (c - 0.5 * (p.captures() - 1)) * p.capture_interval_us / 1000.0;
}

// What the sensor computes from one pixel's raw captures (frequency-major, phase_steps each):
// every capture correlates the returns it saw, c_m = L + A' cos(phi' - 2 pi m / N) with the
// indirect ratio applied (a miss: no light); N-bucket demodulation per frequency, unwrapping.
MixedPixel demodulate_captures(const ToFModel& model, const MixedPixel* raw,
                               const IndirectRatio& r) {
  const ToFPreset& p = model.preset();
  const std::vector<double>& k = model.wavenumbers_per_mm();
  const int steps = p.phase_steps, nf = static_cast<int>(k.size());
  MixedPixel out;
  FrequencyPhase phases[kMaxFrequencies];
  double hint_sum = 0, hint_w = 0, light = 0, amplitude = 0;
  for (int f = 0; f < nf; ++f) {
    const auto fi = static_cast<std::size_t>(f);
    double c[8] = {};
    for (int m = 0; m < steps; ++m) {
      const MixedPixel& px = raw[f * steps + m];
      if (!px.hit) continue;
      out.hit = true;
      const FrequencyPhase d = disturbed(k[fi], px.radial_mm, px.amplitude, r.phasor[fi]);
      const double dc = px.light * (1.0 + r.light);
      c[m] = dc + d.amplitude * std::cos(d.phase - 2.0 * std::numbers::pi * m / steps);
      light += dc;
      hint_sum += px.amplitude * px.radial_mm;
      hint_w += px.amplitude;
    }
    phases[f] = demodulate(c, steps, k[fi]);
    amplitude += phases[f].amplitude / nf;
  }
  if (!out.hit || hint_w <= 0) return MixedPixel{};
  out.radial_mm = unwrap_distance(phases, nf, kSearchRange * p.max_range_mm, hint_sum / hint_w);
  out.amplitude = amplitude;
  out.light = light / (nf * steps);
  return out;
}

// Poses equal but for rounding (keys held still are slerped: ~1e-13 mm, ~1e-16 rad apart).
bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).cwiseAbs().maxCoeff() <= 1e-6 &&
         (a.linear() - b.linear()).cwiseAbs().maxCoeff() <= 1e-9;
}

}  // namespace

std::vector<SceneState> Renderer::capture_states(int frame, const SceneState& at_frame) const {
  const ToFPreset& p = model_.preset();
  const double t = scene_.t_ms(frame);
  std::vector<SceneState> states;
  for (int c = 0; c < p.captures(); ++c) {
    SceneState s = scene_state(scene_, capture_time_ms(p, t, c), options_.seed);
    if (same_pose(s.camera_to_world, at_frame.camera_to_world)) {
      s.camera_to_world = at_frame.camera_to_world;
    }
    for (std::size_t o = 0; o < s.object_to_world.size(); ++o) {
      if (same_pose(s.object_to_world[o], at_frame.object_to_world[o])) {
        s.object_to_world[o] = at_frame.object_to_world[o];
      }
    }
    states.push_back(std::move(s));
  }
  return states;
}

bool Renderer::moves_during_frame(const std::vector<SceneState>& captures,
                                  const SceneState& at_frame) const {
  for (const SceneState& s : captures) {
    if (!s.camera_to_world.isApprox(at_frame.camera_to_world, 0.0)) return true;
    for (std::size_t o = 0; o < s.object_to_world.size(); ++o) {
      if (!s.object_to_world[o].isApprox(at_frame.object_to_world[o], 0.0)) return true;
    }
  }
  return false;
}

std::vector<Eigen::AlignedBox2i> Renderer::moving_boxes(const std::vector<SceneState>& captures,
                                                        const SceneState& at_frame) const {
  CoverMask cover(model_.preset().depth, kCoverTilePx, 2.0);
  const Eigen::Isometry3d world_to_camera = at_frame.camera_to_world.inverse();
  for (const SceneState& s : captures) {
    if (!s.camera_to_world.isApprox(at_frame.camera_to_world, 0.0)) return {roi()};
    for (std::size_t o = 0; o < s.object_to_world.size(); ++o) {
      if (s.object_to_world[o].isApprox(at_frame.object_to_world[o], 0.0)) continue;
      // Where it is at this capture, and where it is at the frame's time (no longer there).
      for (const Eigen::Isometry3d* pose : {&s.object_to_world[o], &at_frame.object_to_world[o]}) {
        for (const Part& part : scene_.objects[o].parts) {
          if (!cover.add(*part.mesh, world_to_camera * *pose)) return {roi()};
        }
      }
    }
  }
  return cover.rects(roi());
}

namespace {

// Pixel i from its raw captures (`raw[c]` holds capture c's returns there).
void demodulate_pixel(const ToFModel& model, const std::vector<MixedImage>& raw, std::size_t i,
                      const IndirectRatio& r, MixedImage& mixed) {
  MixedPixel samples[kMaxFrequencies * 8];
  double albedo = 0;
  for (std::size_t c = 0; c < raw.size(); ++c) {
    samples[c] = raw[c].pixels[i];
    albedo += raw[c].albedo[i];
  }
  mixed.pixels[i] = demodulate_captures(model, samples, r);
  mixed.albedo[i] = static_cast<float>(albedo / static_cast<double>(raw.size()));
}

}  // namespace

MixedImage Renderer::mix_captures(const std::vector<SceneState>& states,
                                  const SceneState& frame_state, ToFImage& out,
                                  const IndirectField* indirect, const MixedImage& at_frame) const {
  const int captures = static_cast<int>(states.size());
  const std::vector<Eigen::AlignedBox2i> boxes = moving_boxes(states, frame_state);
  // Each capture renders only where something moves; elsewhere it sees the frame's returns.
  std::vector<MixedImage> raw(boxes.empty() ? 0 : states.size());
  ToFImage scratch = out;  // the captures' masks and sample counts are not the frame's
  for (int c = 0; c < captures && !boxes.empty(); ++c) {
    const SceneState& s = states[static_cast<std::size_t>(c)];
    raycaster_->set_state(s);
    for (const Eigen::AlignedBox2i& b : boxes) {
      mix_returns_into(model_, *raycaster_, options_, s, b, scratch,
                       raw[static_cast<std::size_t>(c)]);
    }
  }
  raycaster_->set_state(frame_state);  // colour and truth: the frame's time
  // A pixel that sees the frame's returns at every capture measures what the still sensor does
  // (N-bucket demodulation of equal captures gives back their phase).
  MixedImage mixed = at_frame;
  if (indirect) {
    // The boxes' pixels are demodulated from the captures below, with their multipath there.
    std::vector<std::uint8_t> in_box(mixed.pixels.size(), 0);
    for (const Eigen::AlignedBox2i& b : boxes) {
      for (int y = b.min().y(); y <= b.max().y(); ++y) {
        std::fill_n(
            in_box.begin() + static_cast<std::ptrdiff_t>(pixel_index(mixed, b.min().x(), y)),
            b.max().x() - b.min().x() + 1, std::uint8_t{1});
      }
    }
    add_indirect(*indirect, out.mask, mixed, &in_box);
  }
  for (const Eigen::AlignedBox2i& b : boxes) {
    tbb::parallel_for(tbb::blocked_range<int>(b.min().y(), b.max().y() + 1, 8),
                      [&](const tbb::blocked_range<int>& rows) {
                        for (int y = rows.begin(); y < rows.end(); ++y) {
                          for (int x = b.min().x(); x <= b.max().x(); ++x) {
                            const std::size_t i = pixel_index(mixed, x, y);
                            IndirectRatio r;
                            if (indirect && out.mask(x, y) > 0)
                              r = pixel_ratio(*indirect, at_frame, x, y, out.mask(x, y) - 1);
                            demodulate_pixel(model_, raw, i, r, mixed);
                          }
                        }
                      });
  }
  return mixed;
}

}  // namespace tofnav::sim
