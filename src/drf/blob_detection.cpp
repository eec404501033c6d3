#include "drf/blob_detection.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <Eigen/Eigenvalues>

namespace tofnav::drf {
namespace {

// Median, MAD and the brightest value from a histogram (16-bit values), O(n). The histogram
// is the caller's (one per thread: no page faults for a fresh 256 KB every frame).
void robust_background(const Image16& image, std::vector<std::uint32_t>& hist, double& median,
                       double& sigma, double& brightest) {
  hist.assign(65536, 0);
  for (const auto v : image.pixels) ++hist[v];
  const std::size_t half = image.size() / 2;
  std::size_t acc = 0;
  int med = 0;
  for (int v = 0; v < 65536; ++v) {
    acc += hist[static_cast<std::size_t>(v)];
    if (acc > half) {
      med = v;
      break;
    }
  }
  int top = 65535;
  while (top > 0 && hist[static_cast<std::size_t>(top)] == 0) --top;
  brightest = top;
  // MAD: the median of |v - med|, accumulated outwards from the median.
  acc = hist[static_cast<std::size_t>(med)];
  int d = 0;
  while (acc <= half && d < 65536) {
    ++d;
    if (med - d >= 0) acc += hist[static_cast<std::size_t>(med - d)];
    if (med + d < 65536) acc += hist[static_cast<std::size_t>(med + d)];
  }
  median = med;
  sigma = std::max(1.4826 * d, 1.0);
}

// Least-squares circle through the edge points (geometric distance, Gauss-Newton from `start`):
// the centre, or nullopt when the fit does not converge near `start`.
std::optional<Eigen::Vector2d> fit_circle_centre(const std::vector<Eigen::Vector2d>& edge,
                                                 const Eigen::Vector2d& start, double max_shift) {
  if (edge.size() < 6) return std::nullopt;
  Eigen::Vector2d c = start;
  double radius = 0.0;
  for (const auto& e : edge) radius += (e - c).norm();
  radius /= static_cast<double>(edge.size());
  for (int it = 0; it < 10; ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const auto& e : edge) {
      const Eigen::Vector2d v = e - c;
      const double dist = v.norm();
      if (!(dist > 1e-9)) return std::nullopt;
      // residual dist - R; d/dc = -v / dist, d/dR = -1
      const Eigen::Vector3d j(-v.x() / dist, -v.y() / dist, -1.0);
      jtj += j * j.transpose();
      jtr += j * (dist - radius);
    }
    const Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
    if (!step.allFinite()) return std::nullopt;
    c += step.head<2>();
    radius += step.z();
    if (step.norm() < 1e-6) break;
  }
  if (!c.allFinite() || (c - start).norm() > max_shift || !(radius > 0.0)) return std::nullopt;
  return c;
}

// One 8-connected component above the threshold, grown from a seed pixel.
struct Component {
  std::vector<int> pixels;
  int min_x = 0, max_x = 0, min_y = 0, max_y = 0;
  double peak = 0.0;
};

void grow_component(const Image16& image, int above, int seed, int id, std::vector<int>& label,
                    std::vector<int>& stack, Component& c) {
  const int w = image.width;
  c.pixels.clear();
  c.min_x = c.max_x = seed % w;
  c.min_y = c.max_y = seed / w;
  c.peak = 0.0;
  label[static_cast<std::size_t>(seed)] = id;
  stack.assign(1, seed);
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    c.pixels.push_back(i);
    const int x = i % w, y = i / w;
    c.min_x = std::min(c.min_x, x), c.max_x = std::max(c.max_x, x);
    c.min_y = std::min(c.min_y, y), c.max_y = std::max(c.max_y, y);
    c.peak = std::max(c.peak, static_cast<double>(image.pixels[static_cast<std::size_t>(i)]));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if (!image.contains(nx, ny)) continue;
        const std::size_t j = static_cast<std::size_t>(ny) * w + nx;
        if (image.pixels[j] <= above || label[j]) continue;
        label[j] = id;
        stack.push_back(static_cast<int>(j));
      }
  }
}

// Weighted moments over the component grown by one pixel (the blob's soft edge), with weights
// I - background - 3 sigma; pixels of other components are left out. False when no weight.
bool weighted_moments(const Image16& image, const std::vector<int>& label, int id,
                      const Component& c, double bg, double sigma, Eigen::Vector2d& centroid,
                      Eigen::Matrix2d& second) {
  const int w = image.width, h = image.height;
  double sw = 0.0;
  Eigen::Vector2d m1 = Eigen::Vector2d::Zero();
  Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();
  for (int y = std::max(0, c.min_y - 1); y <= std::min(h - 1, c.max_y + 1); ++y)
    for (int x = std::max(0, c.min_x - 1); x <= std::min(w - 1, c.max_x + 1); ++x) {
      const std::size_t j = static_cast<std::size_t>(y) * w + x;
      if (label[j] != id && label[j] != 0) continue;
      if (label[j] == 0) {
        // Only neighbours of the component count as its edge.
        bool touches = false;
        for (int dy = -1; dy <= 1 && !touches; ++dy)
          for (int dx = -1; dx <= 1 && !touches; ++dx)
            touches = image.contains(x + dx, y + dy) &&
                      label[static_cast<std::size_t>(y + dy) * w + x + dx] == id;
        if (!touches) continue;
      }
      const double wt = std::max(0.0, image.pixels[j] - bg - 3.0 * sigma);
      if (wt <= 0.0) continue;
      const Eigen::Vector2d p(x, y);
      sw += wt;
      m1 += wt * p;
      m2 += wt * p * p.transpose();
    }
  if (!(sw > 0.0)) return false;
  centroid = m1 / sw;
  second = m2 / sw;
  return true;
}

// A saturated blob's centre from the circle through its edge points: midpoints between a
// component pixel and a 4-neighbour outside it that belongs to no other component.
std::optional<Eigen::Vector2d> disc_centre(const Image16& image, const std::vector<int>& label,
                                           const Component& c, const Eigen::Vector2d& centroid,
                                           const BlobParams& params) {
  const int area = static_cast<int>(c.pixels.size());
  if (!params.disc_centre || area < params.disc_min_area_px) return std::nullopt;
  int at_peak = 0;
  for (const int i : c.pixels) at_peak += image.pixels[static_cast<std::size_t>(i)] >= c.peak;
  if (at_peak < params.disc_saturated_fraction * area) return std::nullopt;
  const int w = image.width;
  std::vector<Eigen::Vector2d> edge;
  for (const int i : c.pixels) {
    const int x = i % w, y = i / w;
    const int nx[4] = {x + 1, x - 1, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int k = 0; k < 4; ++k) {
      if (!image.contains(nx[k], ny[k])) continue;
      if (label[static_cast<std::size_t>(ny[k]) * w + nx[k]] != 0) continue;
      edge.emplace_back(0.5 * (x + nx[k]), 0.5 * (y + ny[k]));
    }
  }
  return fit_circle_centre(edge, centroid, params.disc_max_shift_px);
}

// The blob of a component that passed the area and border tests; nullopt when refused.
std::optional<Blob> describe(const Image16& image, const std::vector<int>& label, int id,
                             const Component& c, double bg, double sigma,
                             const BlobParams& params) {
  Eigen::Vector2d centroid;
  Eigen::Matrix2d second;
  if (!weighted_moments(image, label, id, c, bg, sigma, centroid, second)) return std::nullopt;
  const int area = static_cast<int>(c.pixels.size());
  Blob b;
  b.center = b.centroid = centroid;
  if (const auto centre = disc_centre(image, label, c, centroid, params)) {
    b.center = *centre;
    b.disc_fitted = true;
  }
  const Eigen::Matrix2d cov = second - centroid * centroid.transpose() +
                              Eigen::Matrix2d::Identity() / 12.0;  // pixel extent
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const double l0 = std::max(eig.eigenvalues()[0], 1e-6), l1 = std::max(eig.eigenvalues()[1], 1e-6);
  b.aspect = std::sqrt(l1 / l0);
  b.area_px = area;
  b.peak = c.peak;
  b.fill = area / (4.0 * std::numbers::pi * std::sqrt(l0 * l1));
  b.radius_px = std::sqrt(area / std::numbers::pi);
  if (b.aspect > params.max_aspect) return std::nullopt;
  return b;
}

}  // namespace

BlobDetection detect_blobs(const Image16& image, const BlobParams& params) {
  BlobDetection out;
  if (image.empty()) return out;
  // Per-thread buffers: a frame's 1.5 MB of labels and the histogram are reused.
  thread_local std::vector<std::uint32_t> hist;
  thread_local std::vector<int> label;
  double bg = 0.0, sigma = 1.0, brightest = 0.0;
  robust_background(image, hist, bg, sigma, brightest);
  const double threshold =
      std::max({bg + params.threshold_sigma * sigma, bg + params.peak_fraction * (brightest - bg),
                params.min_threshold});
  out.background = bg;
  out.threshold = threshold;
  // A 16-bit value v is above `threshold` exactly when it is above its integer part.
  const int above = static_cast<int>(std::min(std::floor(threshold), 65535.0));
  const int w = image.width, h = image.height;
  label.assign(image.size(), 0);
  std::vector<int> stack;
  Component c;
  int next = 0;
  for (std::size_t i0 = 0; i0 < image.size(); ++i0) {
    if (image.pixels[i0] <= above || label[i0]) continue;
    grow_component(image, above, static_cast<int>(i0), ++next, label, stack, c);
    const int area = static_cast<int>(c.pixels.size());
    if (area < params.min_area_px || area > params.max_area_px || c.min_x < params.border_px ||
        c.min_y < params.border_px || c.max_x >= w - params.border_px ||
        c.max_y >= h - params.border_px) {
      ++out.rejected;
      continue;
    }
    if (auto b = describe(image, label, next, c, bg, sigma, params)) {
      out.blobs.push_back(*b);
    } else {
      ++out.rejected;
    }
  }
  return out;
}

Image16 luminance16(const ImageRgb& color) {
  Image16 out(color.width, color.height);
  for (std::size_t i = 0; i < color.size(); ++i) {
    const Rgb8& c = color.pixels[i];
    out.pixels[i] =
        static_cast<std::uint16_t>(std::lround(257.0 * (0.299 * c.r + 0.587 * c.g + 0.114 * c.b)));
  }
  return out;
}

}  // namespace tofnav::drf
