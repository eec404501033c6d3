#include "sensor/azure_kinect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "sensor/file_util.hpp"
#include "sensor/json_blocks.hpp"

namespace tofnav::sensor {
namespace {

using json::Field;
using json::must;
using json::refuse;

constexpr const char* kRational = "CALIBRATION_LensDistortionModelRational6KT";
constexpr const char* kBrown = "CALIBRATION_LensDistortionModelBrownConrady";

struct Mode {
  int width, height;           // output image
  int binned, crop_x, crop_y;  // binned sensor size (square), crop offset
};
// Depth modes of the 1024x1024 sensor (SDK transformation.c, mode_info).
constexpr Mode kDepthModes[] = {{1024, 1024, 1024, 0, 0},
                                {512, 512, 512, 0, 0},
                                {640, 576, 1024, 192, 180},
                                {320, 288, 512, 96, 90}};

AzureIntrinsics parse_camera(const Field& cam) {
  AzureIntrinsics a;
  const Field intr = cam.at("Intrinsics");
  a.model_type = must(json::string(intr.at("ModelType")));
  if (a.model_type != kRational && a.model_type != kBrown)
    refuse(intr.at("ModelType"), "unsupported lens model \"" + a.model_type + "\"");
  const Field params = intr.at("ModelParameters");
  const std::size_t n = must(json::array(params))->size();
  if (n < 14) refuse(params, "expected at least 14 numbers (cx cy fx fy k1..k6 codx cody p2 p1)");
  double p[15] = {};
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 15); ++i)
    p[i] = must(json::number(params.at(i)));
  a.cx = p[0], a.cy = p[1], a.fx = p[2], a.fy = p[3];
  a.k1 = p[4], a.k2 = p[5], a.k3 = p[6], a.k4 = p[7], a.k5 = p[8], a.k6 = p[9];
  a.codx = p[10], a.cody = p[11], a.p2 = p[12], a.p1 = p[13];
  a.metric_radius = p[14];
  if (!cam.at("MetricRadius").missing())
    a.metric_radius = must(json::number(cam.at("MetricRadius")));
  a.sensor_width = must(json::int_in(cam.at("SensorWidth"), 1, 16384));
  a.sensor_height = must(json::int_in(cam.at("SensorHeight"), 1, 16384));
  if (!(a.fx > 0 && a.fy > 0)) refuse(params, "focal lengths must be positive");
  return a;
}

}  // namespace

bool AzureIntrinsics::rational() const {
  return model_type == kRational;
}

bool is_azure_calibration(const std::filesystem::path& path) {
  auto text = read_text_file(path, std::size_t{4} << 20);
  if (!text) return false;
  auto root = json::parse(*text, path.string());
  return root && root->is_object() && root->contains("CalibrationInformation");
}

Result<AzureIntrinsics> read_azure_depth_intrinsics(const std::filesystem::path& path) {
  auto text = read_text_file(path);
  if (!text) return text.take_error();
  return parse_azure_depth_intrinsics(*text, path.string());
}

Result<AzureIntrinsics> parse_azure_depth_intrinsics(const std::string& text,
                                                     const std::string& origin) {
  auto root = json::parse(text, origin);
  if (!root) return root.take_error();
  return json::catching([&] {
    const Field cameras = json::root(*root, origin).at("CalibrationInformation").at("Cameras");
    const std::size_t n = must(json::array(cameras))->size();
    for (std::size_t i = 0; i < n; ++i) {
      const Field purpose = cameras.at(i).at("Purpose");
      if (purpose.absent() || !purpose.value->is_string() ||
          purpose.value->get<std::string>() != "CALIBRATION_CameraPurposeDepth")
        continue;
      return parse_camera(cameras.at(i));
    }
    refuse(cameras, "no camera with Purpose CALIBRATION_CameraPurposeDepth");
  });
}

Result<AzureModeCamera> AzureModeCamera::for_mode(const AzureIntrinsics& raw, int width,
                                                  int height) {
  const Mode* mode = nullptr;
  Mode identity{raw.sensor_width, raw.sensor_height, raw.sensor_width, 0, 0};
  if (width == raw.sensor_width && height == raw.sensor_height) mode = &identity;
  if (!mode && raw.sensor_width == 1024 && raw.sensor_height == 1024) {
    for (const Mode& m : kDepthModes)
      if (m.width == width && m.height == height) mode = &m;
  }
  if (!mode) {
    return fail("Azure Kinect calibration: no depth mode of the " +
                std::to_string(raw.sensor_width) + "x" + std::to_string(raw.sensor_height) +
                " sensor gives " + std::to_string(width) + "x" + std::to_string(height) +
                " images (known: 1024x1024, 512x512, 640x576, 320x288)");
  }
  AzureModeCamera c;
  c.p_ = raw;
  // Normalised, corner-origin -> pixels of the mode, centre of the top-left pixel = (0, 0).
  const double sx = mode->binned, sy = mode->binned * double(raw.sensor_height) / raw.sensor_width;
  c.p_.cx = raw.cx * sx - mode->crop_x - 0.5;
  c.p_.cy = raw.cy * sy - mode->crop_y - 0.5;
  c.p_.fx = raw.fx * sx;
  c.p_.fy = raw.fy * sy;
  c.width_ = width;
  c.height_ = height;
  return c;
}

// The SDK's transformation_project_internal (intrinsic_transformation.c), in double.
bool AzureModeCamera::project(const Eigen::Vector2d& xy, Eigen::Vector2d& pixel) const {
  const AzureIntrinsics& p = p_;
  const double xp = xy.x() - p.codx, yp = xy.y() - p.cody;
  const double rs = xp * xp + yp * yp;
  if (p.metric_radius > 0 && rs > p.metric_radius * p.metric_radius) return false;
  const double a = 1 + rs * (p.k1 + rs * (p.k2 + rs * p.k3));
  const double b = 1 + rs * (p.k4 + rs * (p.k5 + rs * p.k6));
  const double d = b != 0 ? a / b : a;
  const double tangential_factor = p.rational() ? 1.0 : 2.0;  // 6KT's xy term has no factor 2
  const double xd = xp * d + (rs + 2 * xp * xp) * p.p2 + tangential_factor * xp * yp * p.p1;
  const double yd = yp * d + (rs + 2 * yp * yp) * p.p1 + tangential_factor * xp * yp * p.p2;
  pixel = {(xd + p.codx) * p.fx + p.cx, (yd + p.cody) * p.fy + p.cy};
  return std::isfinite(pixel.x()) && std::isfinite(pixel.y());
}

bool AzureModeCamera::unproject(const Eigen::Vector2d& pixel, Eigen::Vector2d& xy) const {
  const AzureIntrinsics& p = p_;
  // Start as the SDK does: invert the radial factor at the distorted radius.
  const double xd = (pixel.x() - p.cx) / p.fx - p.codx, yd = (pixel.y() - p.cy) / p.fy - p.cody;
  const double rs = xd * xd + yd * yd;
  const double a = 1 + rs * (p.k1 + rs * (p.k2 + rs * p.k3));
  const double b = 1 + rs * (p.k4 + rs * (p.k5 + rs * p.k6));
  xy = Eigen::Vector2d(xd, yd) * (a != 0 ? b / a : 1.0) + Eigen::Vector2d(p.codx, p.cody);
  // Gauss-Newton with a numerical Jacobian.
  for (int it = 0; it < 30; ++it) {
    Eigen::Vector2d f;
    if (!project(xy, f)) return false;
    const Eigen::Vector2d err = pixel - f;
    if (err.squaredNorm() < 1e-20) return true;
    const Eigen::Matrix2d j = jacobian(xy);
    if (!j.allFinite()) return false;
    const Eigen::Vector2d step = j.partialPivLu().solve(err);
    if (!step.allFinite()) return false;
    xy += step;
  }
  Eigen::Vector2d f;
  return project(xy, f) && (pixel - f).norm() < 1e-6;
}

Eigen::Matrix2d AzureModeCamera::jacobian(const Eigen::Vector2d& xy) const {
  Eigen::Matrix2d j = Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN());
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d plus = xy, minus = xy, fp, fm;
    plus[k] += h;
    minus[k] -= h;
    if (!project(plus, fp) || !project(minus, fm)) return j;
    j.col(k) = (fp - fm) / (2 * h);
  }
  return j;
}

namespace {

// About 16 000 pixels of the mode at any size, for the fit and for its check: each costs an
// iterative unprojection, a file's header chooses the size, and 8 parameters of a smooth lens
// are well determined by far fewer.
int sample_stride(int width, int height) {
  return std::max(
      1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(width) * height / 16384.0))));
}

// Residuals over a grid of the mode's pixels inside the metric radius: projection, and the ray
// that back-projection uses (PinholeCamera::ray, i.e. Brown-Conrady inverted by Newton).
void measure_fit(const AzureModeCamera& mode, int width, int height, AzureCameraFit& fit) {
  const AzureIntrinsics& p = mode.pixel_params();
  double sum2 = 0, ray_sum2 = 0;
  const int every = sample_stride(width, height);
  for (int v = 0; v < height; v += every)
    for (int u = 0; u < width; u += every) {
      Eigen::Vector2d xy;
      const Eigen::Vector2d pixel(u, v);
      if (!mode.unproject(pixel, xy)) continue;
      const double e = (fit.camera.project(Eigen::Vector3d(xy.x(), xy.y(), 1.0)) - pixel).norm();
      const Eigen::Vector3d ray = fit.camera.ray(pixel);
      const double re = std::hypot((ray.x() - xy.x()) * p.fx, (ray.y() - xy.y()) * p.fy);
      sum2 += e * e;
      ray_sum2 += re * re;
      fit.max_px = std::max(fit.max_px, e);
      fit.ray_max_px = std::max(fit.ray_max_px, re);
      ++fit.samples;
    }
  fit.ray_rms_px = fit.samples ? std::sqrt(ray_sum2 / fit.samples) : 0.0;
  fit.rms_px = fit.samples ? std::sqrt(sum2 / fit.samples) : 0.0;
}

}  // namespace

Result<AzureCameraFit> fit_azure_depth_camera(const AzureIntrinsics& raw, int width, int height,
                                              bool ray_weighted) {
  auto mode = AzureModeCamera::for_mode(raw, width, height);
  if (!mode) return mode.take_error();
  const AzureIntrinsics& p = mode->pixel_params();
  AzureCameraFit fit;
  fit.camera.width = width;
  fit.camera.height = height;
  fit.camera.fx = p.fx;
  fit.camera.fy = p.fy;
  fit.camera.cx = p.cx;
  fit.camera.cy = p.cy;

  // Linear least squares in pixels. For a known undistorted point (x, y), s = x^2 + y^2, the
  // pixel of a Brown-Conrady camera is linear in q = (a0 a1 a2 a3 P1 P2 dcx dcy):
  //   u = cx + dcx + fx (x (a0 + a1 s + a2 s^2 + a3 s^3) + 2 P1 x y + P2 (s + 2 x^2))
  //   v = cy + dcy + fy (y (a0 + a1 s + a2 s^2 + a3 s^3) + P1 (s + 2 y^2) + 2 P2 x y)
  // a0 rescales both focal lengths (one more degree of freedom for the rational curve), then
  // k_i = a_i / a0, p_i = P_i / a0, f' = a0 f, c' = c + dc.
  struct Sample {
    Eigen::Vector2d xy, pixel;
  };
  std::vector<Sample> samples;
  const int step = sample_stride(width, height);
  for (int v = 0; v < height; v += step)
    for (int u = 0; u < width; u += step) {
      Eigen::Vector2d xy;
      if (mode->unproject(Eigen::Vector2d(u, v), xy))
        samples.push_back({xy, Eigen::Vector2d(u, v)});
    }
  if (samples.size() < 10)
    return fail("Azure Kinect calibration: too few valid pixels to fit a lens model");
  using Vector8 = Eigen::Matrix<double, 8, 1>;
  Eigen::Matrix<double, 8, 8> ata = Eigen::Matrix<double, 8, 8>::Zero();
  Vector8 atb = Vector8::Zero();
  for (const Sample& s : samples) {
    const double x = s.xy.x(), y = s.xy.y(), r2 = x * x + y * y;
    Eigen::Matrix<double, 2, 8> rows;
    rows.row(0) << x, x * r2, x * r2 * r2, x * r2 * r2 * r2, 2 * x * y, r2 + 2 * x * x, 0, 0;
    rows.row(1) << y, y * r2, y * r2 * r2, y * r2 * r2 * r2, r2 + 2 * y * y, 2 * x * y, 0, 0;
    rows.row(0).head<6>() *= p.fx;
    rows.row(1).head<6>() *= p.fy;
    rows(0, 6) = 1;
    rows(1, 7) = 1;
    Eigen::Vector2d b(s.pixel.x() - p.cx, s.pixel.y() - p.cy);
    // Weigh by the ray error a pixel error causes, diag(f) J^-1 (J = d pixel / d xy of the SDK
    // model): back-projection needs rays, and where the wide lens compresses the periphery a
    // small pixel error is a large ray error.
    if (ray_weighted) {
      const Eigen::Matrix2d j = mode->jacobian(s.xy);
      const Eigen::Matrix2d w = Eigen::Vector2d(p.fx, p.fy).asDiagonal() * j.inverse();
      if (!w.allFinite()) continue;
      rows = w * rows;
      b = w * b;
    }
    ata += rows.transpose() * rows;
    atb += rows.transpose() * b;
  }
  const Vector8 q = ata.ldlt().solve(atb);
  if (!q.allFinite() || !(q[0] > 0))
    return fail("Azure Kinect calibration: the Brown-Conrady fit is degenerate");
  fit.camera.fx = p.fx * q[0];
  fit.camera.fy = p.fy * q[0];
  fit.camera.cx = p.cx + q[6];
  fit.camera.cy = p.cy + q[7];
  fit.camera.distortion = {q[1] / q[0], q[2] / q[0], q[4] / q[0], q[5] / q[0], q[3] / q[0]};

  measure_fit(*mode, width, height, fit);
  return fit;
}

}  // namespace tofnav::sensor
