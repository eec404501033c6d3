#include "calib/rig_calibration.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "calib/json_util.hpp"

namespace tofnav::calib {
namespace {

using detail::field_error;
using detail::get_int;
using detail::get_number;
using detail::get_positive;
using detail::join;
using detail::require;

constexpr const char* kFormat = "tofnav-rig-calibration";

void check_keys(const nlohmann::json& j, std::initializer_list<const char*> keys,
                const std::string& where) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) field_error(join(where, it.key()), "unknown field");
  }
}

camera::PinholeCamera get_camera(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) field_error(where, "expected a camera object");
  check_keys(j, {"width", "height", "fx", "fy", "cx", "cy", "distortion"}, where);
  camera::PinholeCamera c;
  c.width = get_int(require(j, "width", where), join(where, "width"), 1, 65535);
  c.height = get_int(require(j, "height", where), join(where, "height"), 1, 65535);
  c.fx = get_positive(require(j, "fx", where), join(where, "fx"));
  c.fy = get_positive(require(j, "fy", where), join(where, "fy"));
  c.cx = get_number(require(j, "cx", where), join(where, "cx"));
  c.cy = get_number(require(j, "cy", where), join(where, "cy"));
  const auto& d = require(j, "distortion", where);
  const std::string dw = join(where, "distortion");
  if (!d.is_array() || d.size() != 5) field_error(dw, "expected [k1, k2, p1, p2, k3]");
  c.distortion = {get_number(d[0], dw + "[0]"), get_number(d[1], dw + "[1]"),
                  get_number(d[2], dw + "[2]"), get_number(d[3], dw + "[3]"),
                  get_number(d[4], dw + "[4]")};
  return c;
}

nlohmann::ordered_json camera_to_json(const camera::PinholeCamera& c) {
  const auto d = c.distortion.as_array();
  return {{"width", c.width}, {"height", c.height}, {"fx", c.fx},     {"fy", c.fy},
          {"cx", c.cx},       {"cy", c.cy},         {"distortion", d}};
}

Eigen::Isometry3d get_rigid(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 16) field_error(where, "expected 16 numbers (row-major 4x4)");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    m(i / 4, i % 4) =
        get_number(j[static_cast<std::size_t>(i)], where + "[" + std::to_string(i) + "]");
  }
  if (std::abs(m(3, 0)) + std::abs(m(3, 1)) + std::abs(m(3, 2)) + std::abs(m(3, 3) - 1) > 1e-9) {
    field_error(where, "last row must be 0 0 0 1");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (ortho > 1e-6 || r.determinant() < 0) {
    field_error(where, "the rotation is not orthonormal and right-handed (|R'R - I| = " +
                           std::to_string(ortho) + ")");
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

DistanceCorrection get_correction(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) field_error(where, "expected an object");
  check_keys(j, {"model", "min_mm", "max_mm", "coefficients", "knot_spacing_mm"}, where);
  const std::string model = detail::get_string(require(j, "model", where), join(where, "model"));
  if (model != "cubic-bspline") {
    field_error(join(where, "model"), "expected \"cubic-bspline\", got \"" + model + "\"");
  }
  const double lo = get_number(require(j, "min_mm", where), join(where, "min_mm"));
  const double hi = get_number(require(j, "max_mm", where), join(where, "max_mm"));
  if (!(hi > lo)) field_error(join(where, "max_mm"), "must be greater than min_mm");
  const auto& c = require(j, "coefficients", where);
  const std::string cw = join(where, "coefficients");
  if (!c.is_array() || c.size() < 4) field_error(cw, "expected an array of at least 4 numbers");
  std::vector<double> coefficients;
  for (std::size_t i = 0; i < c.size(); ++i) {
    coefficients.push_back(get_number(c[i], cw + "[" + std::to_string(i) + "]"));
  }
  return DistanceCorrection(lo, hi, std::move(coefficients));
}

RigCalibration parse(const nlohmann::json& j) {
  if (!j.is_object()) field_error("", "expected a JSON object");
  check_keys(j,
             {"format", "version", "depth", "color", "depth_to_color", "depth_unit_mm",
              "distance_correction", "report"},
             "");
  const std::string format = detail::get_string(require(j, "format", ""), "format");
  if (format != kFormat) field_error("format", "expected \"" + std::string(kFormat) + "\"");
  const int version = get_int(require(j, "version", ""), "version", 0, 1000);
  if (version != 1) field_error("version", "unsupported version " + std::to_string(version));
  RigCalibration out;
  out.rig.depth = get_camera(require(j, "depth", ""), "depth");
  if (j.contains("color")) {
    out.rig.color = get_camera(j["color"], "color");
    out.rig.depth_to_color = get_rigid(require(j, "depth_to_color", ""), "depth_to_color");
  } else {
    out.rig.color = {};
    out.rig.color.width = out.rig.color.height = 0;
  }
  out.rig.depth_unit_mm = get_positive(require(j, "depth_unit_mm", ""), "depth_unit_mm");
  if (j.contains("distance_correction") && !j["distance_correction"].is_null()) {
    out.distance = get_correction(j["distance_correction"], "distance_correction");
  }
  return out;
}

}  // namespace

Result<RigCalibration> parse_rig_calibration(std::string_view text, const std::string& origin) {
  return detail::parse_json_text<RigCalibration>(text, origin,
                                                 [](const nlohmann::json& j) { return parse(j); });
}

Result<RigCalibration> load_rig_calibration(const std::filesystem::path& path) {
  return detail::load_json_file<RigCalibration>(
      path, "rig calibration", [](std::string_view text, const std::string& origin) {
        return parse_rig_calibration(text, origin);
      });
}

std::string rig_calibration_json(const RigCalibration& c, const std::string& report_json) {
  nlohmann::ordered_json j = {
      {"format", kFormat}, {"version", 1}, {"depth", camera_to_json(c.rig.depth)}};
  if (c.rig.has_color()) {
    j["color"] = camera_to_json(c.rig.color);
    const Eigen::Matrix4d m = c.rig.depth_to_color.matrix();
    std::vector<double> v;
    for (int i = 0; i < 16; ++i) v.push_back(m(i / 4, i % 4));
    j["depth_to_color"] = v;
  }
  j["depth_unit_mm"] = c.rig.depth_unit_mm;
  if (!c.distance.empty()) {
    j["distance_correction"] = {{"model", "cubic-bspline"},
                                {"min_mm", c.distance.min_mm()},
                                {"max_mm", c.distance.max_mm()},
                                {"knot_spacing_mm", c.distance.knot_spacing_mm()},
                                {"coefficients", c.distance.coefficients()}};
  }
  if (!report_json.empty()) j["report"] = nlohmann::ordered_json::parse(report_json);
  return j.dump(2) + "\n";
}

Status save_rig_calibration(const std::filesystem::path& path, const RigCalibration& c,
                            const std::string& report_json) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return fail(path.string() + ": cannot write the rig calibration");
  out << rig_calibration_json(c, report_json);
  if (!out) return fail(path.string() + ": write failed");
  return ok_status();
}

std::string camera_json(const camera::PinholeCamera& camera) {
  return camera_to_json(camera).dump(2);
}

Result<camera::PinholeCamera> parse_camera(std::string_view text, const std::string& origin) {
  nlohmann::json j;
  if (JsonParseError e; !parse_json_named(text, j, e)) {
    if (e.out_of_range) return fail(origin + ": " + e.message());
    return fail(origin + ": not valid JSON (byte " + std::to_string(e.byte) + ")");
  }
  try {
    return get_camera(j.contains("camera") ? j["camera"] : j, j.contains("camera") ? "camera" : "");
  } catch (const detail::FieldError& e) {
    return fail(origin + ": " + e.message);
  }
}

}  // namespace tofnav::calib
