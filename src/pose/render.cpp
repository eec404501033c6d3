#include "pose/render.hpp"

#include <algorithm>
#include <cmath>

#include "pose/measured_normal.hpp"

namespace tofnav::pose {

namespace {

/// A model sample as a disc on its tangent plane, and the square of pixels around it.
struct Splat {
  float u0, u1, v0, v1;
  Eigen::Vector3f point, normal;
  float radius;  ///< of the sample's disc on its tangent plane, mm
};

/// The camera-facing samples of the model at `model_to_camera` that reach the image, as
/// splats. Each sample is a disc on its tangent plane, 0.8 x spacing in radius (the
/// voxel-thinned samples lie up to about 1.5 steps apart), at least half a pixel's diagonal
/// (far samples denser than the pixels still cover every pixel's ray); samples facing away are
/// left out (the surface in front of them covers them, and a gap in it would show the back
/// side).
std::vector<Splat> splats_of(const Model& model, const Eigen::Isometry3d& model_to_camera,
                             const camera::PinholeCamera& camera) {
  const bool plain = camera.distortion.is_zero();
  const Eigen::Matrix3f r = model_to_camera.linear().cast<float>();
  const Eigen::Vector3f t = model_to_camera.translation().cast<float>();
  constexpr float reach = 0.8f;
  const float spacing = float(model.sample_step_mm);
  std::vector<Splat> splats;
  splats.reserve(model.points.size());
  for (std::size_t i = 0; i < model.points.size(); ++i) {
    const Eigen::Vector3f p = r * model.points[i] + t;
    const Eigen::Vector3f normal = r * model.normals[i];
    if (!(p.z() > 1e-3f) || normal.dot(p) >= 0) continue;
    float u, v;
    if (plain) {
      u = float(camera.fx) * p.x() / p.z() + float(camera.cx);
      v = float(camera.fy) * p.y() / p.z() + float(camera.cy);
    } else {
      const Eigen::Vector2d uv = camera.project(p.cast<double>());
      u = float(uv.x()), v = float(uv.y());
    }
    const float radius = std::max(reach * spacing, 0.71f * p.z() / float(camera.fx));
    const float ru = radius * float(camera.fx) / p.z(), rv = radius * float(camera.fy) / p.z();
    Splat s{u - ru, u + ru, v - rv, v + rv, p, normal, radius};
    if (!(s.u1 > -0.5f && s.v1 > -0.5f && s.u0 < camera.width - 0.5f &&
          s.v0 < camera.height - 0.5f)) {
      continue;
    }
    splats.push_back(s);
  }
  return splats;
}

/// The unit-z ray (x/z, y/z) of every pixel of `out`'s box, the lens model inverted once per
/// pixel when the camera has distortion.
std::vector<Eigen::Vector2f> box_rays(const ModelDepth& out, const camera::PinholeCamera& camera) {
  const bool plain = camera.distortion.is_zero();
  std::vector<Eigen::Vector2f> rays(static_cast<std::size_t>(out.width) * out.height);
  for (int v = out.y0; v < out.y0 + out.height; ++v) {
    for (int u = out.x0; u < out.x0 + out.width; ++u) {
      Eigen::Vector2f& ray = rays[static_cast<std::size_t>(v - out.y0) * out.width + (u - out.x0)];
      if (plain) {
        ray = {(float(u) - float(camera.cx)) / float(camera.fx),
               (float(v) - float(camera.cy)) / float(camera.fy)};
      } else {
        ray = camera.ray(Eigen::Vector2d(u, v)).head<2>().cast<float>();
      }
    }
  }
  return rays;
}

/// A pixel whose ray meets a sample's disc gets the depth of that point (a slanted face stays
/// flat instead of stepping towards the camera by its slope x the splat's size; a grazing
/// disc at the outline does not widen the silhouette). Where splats overlap, one nearer by
/// more than a spacing hides the others (another surface in front); among those within a
/// spacing of each other (the same surface, or two faces meeting at an edge) the sample
/// nearest the pixel in the image wins, so a face's plane does not overhang its edge.
void draw(const Splat& s, const std::vector<Eigen::Vector2f>& rays, float spacing,
          std::vector<float>& nearest, ModelDepth& out) {
  const int x0 = out.x0, y0 = out.y0, x1 = out.x0 + out.width - 1, y1 = out.y0 + out.height - 1;
  const int u0 = std::max(x0, int(std::ceil(s.u0))), u1 = std::min(x1, int(std::floor(s.u1)));
  const int v0 = std::max(y0, int(std::ceil(s.v0))), v1 = std::min(y1, int(std::floor(s.v1)));
  const float np = s.normal.dot(s.point);
  const float su = 0.5f * (s.u0 + s.u1), sv = 0.5f * (s.v0 + s.v1);
  for (int v = v0; v <= v1; ++v) {
    const std::size_t row = static_cast<std::size_t>(v - y0) * out.width;
    for (int u = u0; u <= u1; ++u) {
      const std::size_t k = row + (u - x0);
      const float rx = rays[k].x(), ry = rays[k].y();
      const float nr = s.normal.x() * rx + s.normal.y() * ry + s.normal.z();
      if (!(nr < 0)) continue;  // the ray runs along or behind the sample's plane
      const float z = np / nr;
      // Within the sample's disc: a grazing sample at the outline covers the pixels its disc
      // covers, not a square around it.
      const Eigen::Vector3f hit(rx * z, ry * z, z);
      if ((hit - s.point).squaredNorm() > s.radius * s.radius) continue;
      const float d2 = (float(u) - su) * (float(u) - su) + (float(v) - sv) * (float(v) - sv);
      const float current = out.z[k];
      const bool wins = current == ModelDepth::kEmpty || z < current - spacing ||
                        (z <= current + spacing && d2 < nearest[k]);
      if (wins) {
        out.z[k] = z;
        out.normal[k] = s.normal;
        nearest[k] = d2;
      }
    }
  }
}

}  // namespace

void render_model_depth(const Model& model, const Eigen::Isometry3d& model_to_camera,
                        const camera::PinholeCamera& camera, ModelDepth& out) {
  out.width = out.height = 0;
  out.z.clear();
  const std::vector<Splat> splats = splats_of(model, model_to_camera, camera);
  if (splats.empty()) return;
  float bx0 = float(camera.width), by0 = float(camera.height), bx1 = -1, by1 = -1;
  for (const Splat& s : splats) {
    bx0 = std::min(bx0, s.u0), by0 = std::min(by0, s.v0);
    bx1 = std::max(bx1, s.u1), by1 = std::max(by1, s.v1);
  }
  const int x0 = std::max(0, int(std::ceil(bx0))), y0 = std::max(0, int(std::ceil(by0)));
  const int x1 = std::min(camera.width - 1, int(std::floor(bx1)));
  const int y1 = std::min(camera.height - 1, int(std::floor(by1)));
  if (x1 < x0 || y1 < y0) return;
  out.x0 = x0, out.y0 = y0, out.width = x1 - x0 + 1, out.height = y1 - y0 + 1;
  out.z.assign(static_cast<std::size_t>(out.width) * out.height, ModelDepth::kEmpty);
  out.normal.assign(out.z.size(), Eigen::Vector3f::Zero());
  const std::vector<Eigen::Vector2f> rays = box_rays(out, camera);
  std::vector<float> nearest(out.z.size(), 0.0f);  // squared image distance of the winner
  for (const Splat& s : splats) draw(s, rays, float(model.sample_step_mm), nearest, out);
}

namespace {

/// The nearest-sample normal of a covered pixel (zero outside).
Eigen::Vector3f normal_at(const ModelDepth& d, int x, int y) {
  if (x < d.x0 || y < d.y0 || x >= d.x0 + d.width || y >= d.y0 + d.height) {
    return Eigen::Vector3f::Zero();
  }
  return d.normal[static_cast<std::size_t>(y - d.y0) * d.width + (x - d.x0)];
}

void account(float model_z, const Eigen::Vector3f& model_normal, float measured_z, bool measured,
             const Eigen::Vector3f* measured_normal, float min_agreement, float tolerance,
             ExplainedPixels& e) {
  if (model_z == ModelDepth::kEmpty) return;
  ++e.silhouette;
  if (!measured) {
    ++e.missing;
  } else if (measured_z > model_z + tolerance) {
    ++e.violated;
  } else if (measured_z < model_z - tolerance) {
    ++e.occluded;
  } else if (measured_normal != nullptr &&
             std::abs(measured_normal->dot(model_normal)) < min_agreement) {
    ++e.misaligned;
  } else {
    ++e.explained;
  }
}

}  // namespace

PixelComparison compare_explanations(const ModelDepth& a, const ModelDepth& b,
                                     const camera::OrganizedCloud& cloud,
                                     const camera::PinholeCamera& camera,
                                     const VerifyParams& params, double tolerance_scale) {
  PixelComparison out;
  if (a.width == 0 && b.width == 0) return out;
  auto box_of = [](const ModelDepth& d, int& x0, int& y0, int& x1, int& y1) {
    if (d.width == 0) return;
    x0 = std::min(x0, d.x0), y0 = std::min(y0, d.y0);
    x1 = std::max(x1, d.x0 + d.width - 1), y1 = std::max(y1, d.y0 + d.height - 1);
  };
  int x0 = cloud.width, y0 = cloud.height, x1 = -1, y1 = -1;
  box_of(a, x0, y0, x1, y1);
  box_of(b, x0, y0, x1, y1);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const float za = a.at(x, y), zb = b.at(x, y);
      if (za == ModelDepth::kEmpty && zb == ModelDepth::kEmpty) continue;
      const float z_model = std::min(za, zb);
      const float tolerance =
          float((params.tolerance_mm + params.tolerance_rel * z_model) * tolerance_scale);
      const Eigen::Vector3f& m = cloud.at(x, y);
      const bool measured = camera::OrganizedCloud::valid(m);
      const float z = m.z();
      // A depth step next to the pixel: mixed, left out.
      if (measured && detail::on_depth_step(cloud, x, y, z, 2 * tolerance)) continue;
      ++out.region;
      out.overlap += za != ModelDepth::kEmpty && zb != ModelDepth::kEmpty;
      // The measured normal decides only where a model's depth agrees.
      const bool agrees =
          measured && (std::abs(z - za) <= tolerance || std::abs(z - zb) <= tolerance);
      Eigen::Vector3f n;
      const Eigen::Vector3f* measured_n = nullptr;
      if (agrees && params.min_normal_agreement > -1) {
        const int r = std::max(
            1, static_cast<int>(std::lround(0.5 * params.normal_baseline_mm * camera.fx / z)));
        if (detail::measured_normal(cloud, x, y, r, 4.0f * tolerance + float(2 * r * z / camera.fx),
                                    tolerance, n) == detail::MeasuredNormal::ok) {
          measured_n = &n;
        }
      }
      const float agreement = float(params.min_normal_agreement);
      account(za, normal_at(a, x, y), z, measured, measured_n, agreement, tolerance, out.a);
      account(zb, normal_at(b, x, y), z, measured, measured_n, agreement, tolerance, out.b);
    }
  }
  return out;
}

}  // namespace tofnav::pose
