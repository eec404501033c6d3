#include "model/instrument_mesh.hpp"

#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

namespace tofnav::model {
namespace {

std::string format(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

/// Drops the faces with a non-finite vertex or no area and the vertices no face uses.
Result<CleanReport> clean(geometry::Mesh& mesh, std::size_t max_faces) {
  CleanReport r;
  r.faces_in = mesh.faces.size();
  if (mesh.faces.empty()) return fail("the mesh has no triangles (an instrument model needs them)");
  if (mesh.faces.size() > max_faces) {
    return fail(format("the mesh has %zu triangles, more than %zu: decimate it", mesh.faces.size(),
                       max_faces));
  }
  std::vector<std::uint8_t> used(mesh.vertices.size(), 0);
  std::vector<std::array<std::int32_t, 3>> faces;
  for (const auto& f : mesh.faces) {
    for (std::int32_t i : f) {
      if (i < 0 || static_cast<std::size_t>(i) >= mesh.vertices.size()) {
        return fail(format("a face refers to vertex %d of %zu", i, mesh.vertices.size()));
      }
    }
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    if (!(a.allFinite() && b.allFinite() && c.allFinite())) {
      ++r.non_finite;
      continue;
    }
    const double area2 = (b - a).cross(c - a).norm();
    if (!(area2 > 0) || !std::isfinite(area2)) {
      ++r.degenerate;
      continue;
    }
    for (std::int32_t i : f) used[static_cast<std::size_t>(i)] = 1;
    faces.push_back(f);
  }
  // The used vertices, in their order.
  std::vector<std::int32_t> remap(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3f> vertices;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!used[i]) continue;
    remap[i] = static_cast<std::int32_t>(vertices.size());
    vertices.push_back(mesh.vertices[i]);
  }
  for (auto& f : faces)
    for (std::int32_t& i : f) i = remap[static_cast<std::size_t>(i)];
  if (faces.empty()) {
    return fail(
        format("none of the %zu triangles is usable (%zu with a non-finite vertex, %zu "
               "of zero area)",
               r.faces_in, r.non_finite, r.degenerate));
  }
  r.normals_dropped = mesh.has_normals();
  mesh.vertices = std::move(vertices);
  mesh.faces = std::move(faces);
  mesh.normals.clear();
  mesh.colors.clear();
  mesh.organized_width = mesh.organized_height = 0;
  return r;
}

double diagonal(const geometry::Mesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& v : mesh.vertices) box.extend(v.cast<double>());
  return box.diagonal().norm();
}

std::string vec(const Eigen::Vector3d& v, int decimals) {
  return format("(%.*f, %.*f, %.*f)", decimals, v.x(), decimals, v.y(), decimals, v.z());
}

std::string frame_message(const InstrumentMesh& m) {
  const FrameCheck& f = m.frame;
  const std::string where = f.centre_given ? "cup centre (given)" : "cup centre";
  const std::string axis = f.axis_given ? "axis (given)" : "axis";
  if (!f.frame_known) {
    return "frame: no cup sphere found at either end; the file's frame is used as it is";
  }
  if (m.frame_moved) {
    return format("frame: moved: %s %s mm to the origin (%.2f mm), %s %s turned %.2f deg onto +Z",
                  where.c_str(), vec(f.centre, 2).c_str(), f.centre_offset_mm, axis.c_str(),
                  vec(f.axis, 4).c_str(), f.axis_angle_deg);
  }
  if (f.frame_ok) {
    return format(
        "frame: as in the file (cup centre %.3f mm from the origin, axis %.3f deg from "
        "+Z)",
        f.centre_offset_mm, f.axis_angle_deg);
  }
  return format(
      "frame: %s the file: the %s is %.2f mm from the origin and the %s %.2f deg from "
      "+Z",
      m.frame_checked_only ? "off in" : "kept as in", where.c_str(), f.centre_offset_mm,
      axis.c_str(), f.axis_angle_deg);
}

}  // namespace

std::optional<FrameMode> parse_frame_mode(std::string_view text) {
  if (text == "auto") return FrameMode::automatic;
  if (text == "file") return FrameMode::file;
  return std::nullopt;
}

std::vector<std::string> InstrumentMesh::messages() const {
  std::vector<std::string> out;
  const std::string unit(to_string(units.units));
  out.push_back(units.guessed
                    ? format("units: %s, guessed from the size (%.4g in the file = %.1f mm "
                             "across; --model-units sets them)",
                             unit.c_str(), units.size_file, units.size_mm)
                    : format("units: %s (--model-units): %.4g in the file = %.1f mm across",
                             unit.c_str(), units.size_file, units.size_mm));
  if (clean.non_finite + clean.degenerate > 0) {
    out.push_back(
        format("triangles: dropped %zu with a non-finite vertex and %zu of zero area, "
               "of %zu",
               clean.non_finite, clean.degenerate, clean.faces_in));
  }
  const OrientationReport& o = orientation;
  out.push_back(format(
      "winding: %zu of %zu faces reversed (%d closed patches by ray parity%s, "
      "%d open by the side they are seen from%s); enclosed volume %.1f cm3",
      o.reversed, o.faces, o.closed_patches,
      o.volume_decided ? format(", %d by volume", o.volume_decided).c_str() : "", o.open_patches,
      o.ambiguous_patches ? format(", %d ambiguous", o.ambiguous_patches).c_str() : "",
      o.closed_volume / 1000.0));
  if (frame.cup_found) {
    out.push_back(
        format("cup sphere: radius %.2f mm, RMS %.3f mm over %d vertices, centre %s mm, "
               "%.2f mm from the origin",
               frame.cup.radius, frame.cup_rms_mm, frame.cup_vertices,
               vec(frame.cup.center, 2).c_str(), frame.cup.center.norm()));
  }
  out.push_back(frame_message(*this));
  if (frame.asymmetry_mm < 0) {
    out.push_back("symmetry: not measured (no slice of the outline all round the axis)");
  } else {
    out.push_back(format("symmetry: %s about the axis (outline varies %.2f mm around it)%s",
                         frame.symmetric ? "symmetric" : "NOT symmetric", frame.asymmetry_mm,
                         frame.symmetric ? ""
                                         : "; the tracker assumes the spin about Z is "
                                           "unobservable"));
  }
  return out;
}

Result<InstrumentMesh> prepare_instrument_mesh(geometry::Mesh mesh,
                                               const InstrumentMeshOptions& options) {
  InstrumentMesh out;
  auto cleaned = clean(mesh, options.max_faces);
  if (!cleaned) return cleaned.take_error();
  out.clean = *cleaned;
  auto units = choose_units(diagonal(mesh), options.units, options.units_params);
  if (!units) return units.take_error();
  out.units = *units;
  const double scale = mm_per_unit(units->units);
  if (scale != 1.0)
    for (Eigen::Vector3f& v : mesh.vertices) v = (v.cast<double>() * scale).cast<float>();
  out.orientation = orient_outward(mesh, options.orientation);
  FrameHints hints;
  hints.axis = options.axis;
  if (options.cup_centre) hints.cup_centre = *options.cup_centre * scale;
  out.frame = check_frame(mesh, hints, options.frame_params);
  const bool by_hand = options.axis || options.cup_centre;
  if (options.apply_frame && out.frame.frame_known && !out.frame.frame_ok &&
      (by_hand || options.frame == FrameMode::automatic)) {
    transform_mesh(mesh, out.frame.mesh_to_model);
    out.frame_moved = true;
  }
  out.frame_checked_only = !options.apply_frame;
  out.mesh = std::move(mesh);
  return out;
}

}  // namespace tofnav::model
