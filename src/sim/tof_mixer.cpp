#include "sim/tof_mixer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "sim/materials.hpp"
#include "sim/visibility.hpp"

namespace tofnav::sim {
namespace {

// One return (material, incidence, distance, print): its amplitude, the albedo (for ambient
// light), the extra distance of a subsurface return (materials artefact) and the face normal
// turned towards the camera (multipath).
struct Shaded {
  double amplitude, albedo, extra_mm;
  bool retro = false;  ///< a retro-reflector's return (it carries no multipath)
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
};

// Per-row scratch of the supersampled pixels.
struct RowScratch {
  std::vector<int> full;  // columns (ROI-relative) that get all n x n sub-samples
  std::vector<Eigen::Vector3f> dirs, cast;
  std::vector<Hit> hits, cast_hits;
};

class Mixer {
 public:
  Mixer(const ToFModel& model, const Raycaster& raycaster, const RenderOptions& options,
        const SceneState& state, const Eigen::AlignedBox2i& roi, ToFImage& out, MixedImage& into);
  void run();

 private:
  Eigen::Vector3f ray(double u, double v) const {
    return r_ * pixel_ray(cam_, u, v).normalized().cast<float>();
  }
  std::size_t cell(int x, int y) const {
    return static_cast<std::size_t>(y - gy0_) * static_cast<std::size_t>(gw_) +
           static_cast<std::size_t>(x - gx0_);
  }
  Shaded shade(const Hit& hit, const Eigen::Vector3f& dir) const;
  // Pixel (x, y)'s mixed returns, kept for the artefacts and the noise (emit_tof).
  void emit(int x, int y, const MixedPixel& px, double albedo, double indirect_gain,
            const Eigen::Vector3f& normal) {
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(cam_.width) + x;
    mixed_.pixels[i] = px;
    mixed_.albedo[i] = static_cast<float>(albedo);
    mixed_.indirect_gain[i] = static_cast<float>(indirect_gain);
    if (multipath_) mixed_.normal[i] = normal.normalized();
  }
  void centre_pass();
  bool centre_only(int x, int y) const;
  bool smooth_at_centre(int x, int y, const Hit& c, const Material& m) const;
  void centre_pixel(int x, int y);
  void row(int y, RowScratch& s);
  void full_pixels(int y, RowScratch& s);

  const ToFModel& model_;
  const Raycaster& raycaster_;
  const RenderOptions& options_;
  const camera::PinholeCamera& cam_;
  ToFImage& out_;
  MixedImage& mixed_;
  Eigen::Matrix3f r_;
  Eigen::Vector3f origin_;
  Eigen::AlignedBox2i roi_;
  bool materials_, adaptive_, multipath_;
  int n_, x0_, cols_, gx0_, gy0_, gx1_, gy1_, gw_;
  std::vector<Eigen::Isometry3d> world_to_object_;
  double pixel_angle_, sub_pixel_angle_;
  double tent_[3] = {0, 1, 0}, quadratic_ = 0;
  std::vector<Hit> centre_hit_;
  std::vector<float> centre_amp_;
  std::vector<std::array<float, 2>> centre_albedo_extra_;  // albedo, subsurface mm
};

Mixer::Mixer(const ToFModel& model, const Raycaster& raycaster, const RenderOptions& options,
             const SceneState& state, const Eigen::AlignedBox2i& roi, ToFImage& out,
             MixedImage& into)
    : model_(model),
      raycaster_(raycaster),
      options_(options),
      cam_(model.preset().depth),
      out_(out),
      mixed_(into),
      r_(state.camera_to_world.linear().cast<float>()),
      origin_(state.camera_to_world.translation().cast<float>()),
      roi_(roi),
      materials_(options.artefacts.materials),
      multipath_(options.artefacts.multipath),
      n_(options.supersampling),
      world_to_object_(world_to_objects(state)) {
  const int w = cam_.width, h = cam_.height, n = n_;
  if (mixed_.width != w || mixed_.pixels.size() != static_cast<std::size_t>(w) * h) {
    mixed_.width = w;
    mixed_.pixels.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), MixedPixel{});
    mixed_.albedo.assign(mixed_.pixels.size(), 0.f);
    mixed_.indirect_gain.assign(mixed_.pixels.size(), 0.f);
  }
  if (multipath_ && mixed_.normal.size() != mixed_.pixels.size()) {
    mixed_.normal.assign(mixed_.pixels.size(), Eigen::Vector3f::Zero());
  }
  x0_ = roi.min().x();
  cols_ = roi.max().x() - x0_ + 1;
  pixel_angle_ = 1.0 / std::max(cam_.fx, cam_.fy);  // rad
  sub_pixel_angle_ = pixel_angle_ / n;              // for prints
  adaptive_ = options.adaptive_supersampling && n >= 3 && n % 2 == 1;
  // The centre rays of the ROI grown by one pixel (the neighbours).
  gx0_ = std::max(roi.min().x() - 1, 0), gy0_ = std::max(roi.min().y() - 1, 0);
  gx1_ = std::min(roi.max().x() + 1, w - 1), gy1_ = std::min(roi.max().y() + 1, h - 1);
  gw_ = gx1_ - gx0_ + 1;
  // Tent weight of a neighbour's centre: the mean over the sub-sample offsets o > 0 of o (the
  // linear interpolation weight of the neighbour at the sub-samples, 1/9 for n = 3).
  double side_weight = 0;
  for (int s = 0; s < n; ++s) side_weight += std::max((s + 0.5) / n - 0.5, 0.0) / n;
  tent_[0] = side_weight, tent_[1] = 1.0 - 2.0 * side_weight, tent_[2] = side_weight;
  // Mean over the sub-sample offsets o of o^2 / 2: a quadratic's mean is its centre value plus
  // this times its second difference.
  for (int s = 0; s < n; ++s) quadratic_ += 0.5 * std::pow((s + 0.5) / n - 0.5, 2) / n;
}

Shaded Mixer::shade(const Hit& hit, const Eigen::Vector3f& dir) const {
  const Material& m = raycaster_.material(hit);
  const Eigen::Vector3f n = raycaster_.normal(hit);
  const double cos_inc = n.dot(dir);
  const Eigen::Vector3f facing = cos_inc > 0 ? Eigen::Vector3f(-n) : n;
  double albedo = m.tof_albedo;
  if (m.checker.active()) {
    const double dark =
        print_dark_fraction(m.checker, world_to_object_[static_cast<std::size_t>(hit.object)],
                            origin_, dir, hit.t, cos_inc, sub_pixel_angle_);
    albedo += dark * (m.checker.dark_tof_albedo - albedo);
  }
  if (!materials_ || m.retro_reflective) {
    return {model_.return_amplitude(albedo, cos_inc, hit.t, m.retro_reflective), albedo, 0.0,
            m.retro_reflective, facing};
  }
  const double diffuse = m.optics.diffuse_albedo >= 0 ? m.optics.diffuse_albedo : albedo;
  const double reflect =
      coaxial_reflectance(m.optics, diffuse, raycaster_.smooth_normal(hit).dot(dir));
  return {model_.amplitude_of_reflectance(reflect, hit.t), diffuse, m.optics.subsurface_mm, false,
          facing};
}

// Adaptive pass 1: the centre ray of every pixel of the grown ROI, its hit and its return.
void Mixer::centre_pass() {
  const auto cells = static_cast<std::size_t>(gw_) * static_cast<std::size_t>(gy1_ - gy0_ + 1);
  centre_hit_.resize(cells);
  centre_amp_.assign(cells, 0.f);
  centre_albedo_extra_.assign(cells, {0.f, 0.f});
  tbb::parallel_for(tbb::blocked_range<int>(gy0_, gy1_ + 1, 4), [&](const tbb::blocked_range<int>&
                                                                        rows) {
    std::vector<Eigen::Vector3f> dirs(static_cast<std::size_t>(gw_));
    for (int y = rows.begin(); y < rows.end(); ++y) {
      for (int i = 0; i < gw_; ++i) dirs[static_cast<std::size_t>(i)] = ray(gx0_ + i, y);
      const std::size_t row = static_cast<std::size_t>(y - gy0_) * gw_;
      raycaster_.intersect(origin_, dirs.data(), gw_, &centre_hit_[row]);
      for (int i = 0; i < gw_; ++i) {
        const std::size_t c = row + static_cast<std::size_t>(i);
        const Hit& hit = centre_hit_[c];
        if (!hit.hit()) continue;
        const Shaded sh = shade(hit, dirs[static_cast<std::size_t>(i)]);
        centre_amp_[c] = static_cast<float>(sh.amplitude);
        centre_albedo_extra_[c] = {static_cast<float>(sh.albedo), static_cast<float>(sh.extra_mm)};
      }
    }
  });
}

// Whether pixel (x, y) can do without its sub-samples: its 3 x 3 centre rays all miss, or
// all hit one part of one object (not retro-reflective, no print edge near), on a surface
// that is smooth at the scale of the sub-samples.
bool Mixer::centre_only(int x, int y) const {
  if (x == 0 || y == 0 || x == cam_.width - 1 || y == cam_.height - 1) return false;
  const Hit& c = centre_hit_[cell(x, y)];
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const Hit& o = centre_hit_[cell(x + dx, y + dy)];
      if (o.hit() != c.hit()) return false;
      if (c.hit() && (o.object != c.object || o.part != c.part)) return false;
    }
  }
  if (!c.hit()) return true;
  const Material& m = raycaster_.material(c);
  if (m.retro_reflective) return false;
  if (materials_ && m.optics.specular > 0) return false;  // a highlight can be sub-pixel
  return smooth_at_centre(x, y, c, m);
}

// No fold, edge or curvature beyond adaptive_curvature, and a uniform print, around (x, y).
bool Mixer::smooth_at_centre(int x, int y, const Hit& c, const Material& m) const {
  const double footprint = c.t * pixel_angle_;  // mm across one pixel at the centre's hit
  const double curvature = options_.adaptive_curvature * footprint;
  const double step = 4.0 * footprint;  // a larger change to a neighbour: a fold, an edge
  const int axes[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (const auto& a : axes) {
    const double tp = centre_hit_[cell(x + a[0], y + a[1])].t;
    const double tm = centre_hit_[cell(x - a[0], y - a[1])].t;
    if (std::abs(tp - c.t) > step || std::abs(tm - c.t) > step) return false;
    if (std::abs(tp + tm - 2.0 * c.t) > curvature) return false;
  }
  if (m.checker.active()) {
    // Uniform print over 3 pixels around the centre (all the 3 x 3 centres' footprints).
    const Eigen::Vector3f dir = ray(x, y);
    const double cos_inc = raycaster_.normal(c).dot(dir);
    const double dark =
        print_dark_fraction(m.checker, world_to_object_[static_cast<std::size_t>(c.object)],
                            origin_, dir, c.t, cos_inc, 3.0 * pixel_angle_);
    if (dark != 0.0 && dark != 1.0) return false;
  }
  return true;
}

// A centre-only pixel: the centre's distance plus the sub-samples' mean on the quadratic through
// the centre distances, and the tent-filtered amplitude of the 3 x 3 centres.
void Mixer::centre_pixel(int x, int y) {
  out_.samples(x, y) = 1;
  const Hit& hit = centre_hit_[cell(x, y)];
  if (!hit.hit()) return;
  out_.mask(x, y) = static_cast<std::uint8_t>(hit.object + 1);
  double amplitude = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      amplitude += tent_[dx + 1] * tent_[dy + 1] * centre_amp_[cell(x + dx, y + dy)];
    }
  }
  // The sub-samples' mean distance on the quadratic through the centre distances
  // (the curvature of a smooth surface; 1/27 of the second differences for n = 3).
  const double d2 = centre_hit_[cell(x + 1, y)].t + centre_hit_[cell(x - 1, y)].t +
                    centre_hit_[cell(x, y + 1)].t + centre_hit_[cell(x, y - 1)].t - 4.0 * hit.t;
  // One return: its distance is the phase's, its amplitude the modulus.
  const double ray_length = pixel_ray(cam_, x, y).norm();
  MixedPixel px;
  px.hit = amplitude > 0;
  const auto& [albedo, extra] = centre_albedo_extra_[cell(x, y)];
  px.radial_mm = hit.t + quadratic_ * d2 + extra;
  const double vignetting = model_.vignetting(1.0 / ray_length);
  px.amplitude = px.light = vignetting * amplitude;
  // Per unit irradiance (1/mm^2): the amplitude of the albedo at 1 mm, frontal.
  emit(x, y, px, albedo, vignetting * model_.amplitude_of_reflectance(albedo, 1.0),
       multipath_ ? raycaster_.facing_normal(hit, ray(x, y)) : Eigen::Vector3f::Zero());
}

void Mixer::row(int y, RowScratch& s) {
  s.full.clear();
  for (int c = 0; c < cols_; ++c) {
    const int x = x0_ + c;
    if (!adaptive_ || !centre_only(x, y)) {
      s.full.push_back(c);
      continue;
    }
    centre_pixel(x, y);
  }
  full_pixels(y, s);
}

// The n x n sub-samples of the row's other pixels, pixel by pixel (coherent packets); each
// pixel's returns are summed in the same order (rows of sub-samples). With adaptive sampling
// the centre sub-sample is pass 1's centre ray (the same ray).
void Mixer::full_pixels(int y, RowScratch& s) {
  const int n = n_, centre = n / 2;
  const std::size_t per_pixel = static_cast<std::size_t>(n * n);
  const std::size_t centre_index = static_cast<std::size_t>(centre * n + centre);
  s.dirs.resize(s.full.size() * per_pixel);
  s.hits.resize(s.dirs.size());
  s.cast.clear();
  for (std::size_t k = 0; k < s.full.size(); ++k) {
    const int x = x0_ + s.full[k];
    for (int sy = 0; sy < n; ++sy) {
      const double v = y + (sy + 0.5) / n - 0.5;
      for (int sx = 0; sx < n; ++sx) {
        const double u = x + (sx + 0.5) / n - 0.5;
        const std::size_t i = static_cast<std::size_t>(sy * n + sx);
        s.dirs[k * per_pixel + i] = ray(u, v);
        if (!adaptive_ || i != centre_index) s.cast.push_back(s.dirs[k * per_pixel + i]);
      }
    }
  }
  s.cast_hits.resize(s.cast.size());
  raycaster_.intersect(origin_, s.cast.data(), static_cast<int>(s.cast.size()), s.cast_hits.data());
  for (std::size_t k = 0, j = 0; k < s.full.size(); ++k) {
    for (std::size_t i = 0; i < per_pixel; ++i) {
      s.hits[k * per_pixel + i] =
          adaptive_ && i == centre_index ? centre_hit_[cell(x0_ + s.full[k], y)] : s.cast_hits[j++];
    }
  }
  for (std::size_t k = 0; k < s.full.size(); ++k) {
    const int x = x0_ + s.full[k];
    out_.samples(x, y) = static_cast<std::uint8_t>(per_pixel);
    PixelReturns acc;
    double albedo = 0, diffuse = 0;
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();
    for (std::size_t i = k * per_pixel; i < (k + 1) * per_pixel; ++i) {
      const Hit& hit = s.hits[i];
      if (!hit.hit()) continue;
      if (i - k * per_pixel == centre_index) {
        out_.mask(x, y) = static_cast<std::uint8_t>(hit.object + 1);
      }
      const Shaded sh = shade(hit, s.dirs[i]);
      model_.add(acc, hit.t + sh.extra_mm, sh.amplitude);
      albedo += sh.albedo;
      if (!sh.retro) {
        diffuse += sh.albedo;
        normal += static_cast<float>(sh.albedo) * sh.normal;
      }
    }
    const double ray_length = pixel_ray(cam_, x, y).norm();
    const double vignetting = model_.vignetting(1.0 / ray_length);
    const auto samples = static_cast<double>(per_pixel);
    emit(x, y, model_.combine(acc, n * n, vignetting), albedo / samples,
         vignetting * model_.amplitude_of_reflectance(diffuse / samples, 1.0), normal);
  }
}

void Mixer::run() {
  if (adaptive_) centre_pass();
  tbb::parallel_for(tbb::blocked_range<int>(roi_.min().y(), roi_.max().y() + 1, 2),
                    [&](const tbb::blocked_range<int>& rows) {
                      RowScratch scratch;
                      scratch.full.reserve(static_cast<std::size_t>(cols_));
                      for (int y = rows.begin(); y < rows.end(); ++y) row(y, scratch);
                    });
}

}  // namespace

MixedImage mix_returns(const ToFModel& model, const Raycaster& raycaster,
                       const RenderOptions& options, const SceneState& state,
                       const Eigen::AlignedBox2i& roi, ToFImage& out) {
  MixedImage mixed;
  Mixer(model, raycaster, options, state, roi, out, mixed).run();
  return mixed;
}

void mix_returns_into(const ToFModel& model, const Raycaster& raycaster,
                      const RenderOptions& options, const SceneState& state,
                      const Eigen::AlignedBox2i& roi, ToFImage& out, MixedImage& into) {
  Mixer(model, raycaster, options, state, roi, out, into).run();
}

}  // namespace tofnav::sim
