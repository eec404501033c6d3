#include "nav/journal_codec.hpp"

#include "geometry/rigid.hpp"
#include "nav/json_fields.hpp"

namespace tofnav::nav {
namespace {

using namespace json_fields;

HipSide side_from(const json& v, const std::string& field) {
  const std::string s = string(v, field);
  if (const auto side = hip_side_from(s)) return *side;
  throw FieldError{field, "expected \"right\" or \"left\", got \"" + s + "\""};
}

TrackStatus status_from(const json& v, const std::string& field) {
  const std::string s = string(v, field);
  const auto st = track_status_from(s);
  if (!st) throw FieldError{field, "expected tracking, lost or unverified, got \"" + s + "\""};
  return *st;
}

json pivot_json(const PivotCalibration& p) {
  return {{"ok", p.ok},
          {"problem", p.problem},
          {"tip_in_marker", to_json(p.tip_in_marker)},
          {"pivot_in_reference", to_json(p.pivot_in_reference)},
          {"rms_mm", p.rms},
          {"max_residual_mm", p.max_residual},
          {"rotation_range_deg", degrees(p.rotation_range)},
          {"samples", p.samples},
          {"tip_sigma_mm", p.tip_sigma},
          {"expected_rms_mm", p.expected_rms}};
}

PivotCalibration pivot_from(const json& v, const std::string& f) {
  PivotCalibration p;
  p.ok = boolean(at(v, f, "ok"), join(f, "ok"));
  p.problem = string(at(v, f, "problem"), join(f, "problem"));
  p.tip_in_marker = vec3(at(v, f, "tip_in_marker"), join(f, "tip_in_marker"));
  p.pivot_in_reference = vec3(at(v, f, "pivot_in_reference"), join(f, "pivot_in_reference"));
  p.rms = number(at(v, f, "rms_mm"), join(f, "rms_mm"));
  p.max_residual = number(at(v, f, "max_residual_mm"), join(f, "max_residual_mm"));
  p.rotation_range = radians(number(at(v, f, "rotation_range_deg"), join(f, "rotation_range_deg")));
  p.samples = static_cast<int>(integer(at(v, f, "samples"), join(f, "samples")));
  p.tip_sigma = number_or(v, f, "tip_sigma_mm", 0.0);  // journals before these fields
  p.expected_rms = number_or(v, f, "expected_rms_mm", 0.0);
  return p;
}

json still_json(const StillPeriod& p) {
  return {{"point", to_json(p.point)}, {"spread_mm", p.spread},      {"rms_mm", p.rms},
          {"samples", p.samples},      {"t_start_ms", p.t_start_ms}, {"t_end_ms", p.t_end_ms}};
}

StillPeriod still_from(const json& v, const std::string& f) {
  StillPeriod p;
  p.point = vec3(at(v, f, "point"), join(f, "point"));
  p.spread = number(at(v, f, "spread_mm"), join(f, "spread_mm"));
  p.rms = number(at(v, f, "rms_mm"), join(f, "rms_mm"));
  p.samples = static_cast<int>(integer(at(v, f, "samples"), join(f, "samples")));
  p.t_start_ms = number(at(v, f, "t_start_ms"), join(f, "t_start_ms"));
  p.t_end_ms = number(at(v, f, "t_end_ms"), join(f, "t_end_ms"));
  return p;
}

json hip_json(const HipCentre& h) {
  return {{"ok", h.ok},
          {"problem", h.problem},
          {"centre_in_reference", to_json(h.centre_in_reference)},
          {"radius_mm", h.radius},
          {"rms_mm", h.rms},
          {"motion_range_deg", degrees(h.motion_range)},
          {"samples", h.samples}};
}

HipCentre hip_from(const json& v, const std::string& f) {
  HipCentre h;
  h.ok = boolean(at(v, f, "ok"), join(f, "ok"));
  h.problem = string(at(v, f, "problem"), join(f, "problem"));
  h.centre_in_reference = vec3(at(v, f, "centre_in_reference"), join(f, "centre_in_reference"));
  h.radius = number(at(v, f, "radius_mm"), join(f, "radius_mm"));
  h.rms = number(at(v, f, "rms_mm"), join(f, "rms_mm"));
  h.motion_range = radians(number(at(v, f, "motion_range_deg"), join(f, "motion_range_deg")));
  h.samples = static_cast<int>(integer(at(v, f, "samples"), join(f, "samples")));
  return h;
}

json landmarks_json(const PelvicLandmarks& l) {
  json j = json::object();
  for (Landmark k : {Landmark::asis_right, Landmark::asis_left, Landmark::pubic_tubercle_right,
                     Landmark::pubic_tubercle_left, Landmark::symphysis}) {
    if (const auto p = l.get(k)) j[std::string(landmark_name(k))] = to_json(*p);
  }
  return j;
}

}  // namespace

std::string setup_to_json(const SessionSetup& s) {
  const NavigationParams& n = s.navigation;
  const LandmarkCheckParams& c = s.checks;
  const json j = {{"side", to_string(n.side)},
                  {"max_age_ms", n.max_age_ms},
                  {"max_skew_ms", n.max_skew_ms},
                  {"final_window_ms", n.final_window_ms},
                  {"final_still_deg", n.final_still_deg},
                  {"cup_axis_in_impactor", to_json(n.cup_axis_in_impactor)},
                  {"safe_zone",
                   {{"inclination_deg", degrees(n.zone.inclination)},
                    {"inclination_tolerance_deg", degrees(n.zone.inclination_tolerance)},
                    {"anteversion_deg", degrees(n.zone.anteversion)},
                    {"anteversion_tolerance_deg", degrees(n.zone.anteversion_tolerance)}}},
                  {"target",
                   {{"radiographic_inclination_deg", degrees(n.target.inclination)},
                    {"radiographic_anteversion_deg", degrees(n.target.anteversion)}}},
                  {"use_pointer", s.use_pointer},
                  {"max_pivot_rms_mm", s.max_pivot_rms},
                  {"checks",
                   {{"inter_asis_min_mm", c.inter_asis_min},
                    {"inter_asis_max_mm", c.inter_asis_max},
                    {"inter_asis_warn_min_mm", c.inter_asis_warn_min},
                    {"inter_asis_warn_max_mm", c.inter_asis_warn_max},
                    {"symphysis_drop_min_mm", c.symphysis_drop_min},
                    {"symphysis_drop_max_mm", c.symphysis_drop_max},
                    {"symphysis_drop_warn_min_mm", c.symphysis_drop_warn_min},
                    {"symphysis_drop_warn_max_mm", c.symphysis_drop_warn_max},
                    {"midline_offset_max_mm", c.midline_offset_max},
                    {"midline_offset_warn_mm", c.midline_offset_warn},
                    {"tubercle_drop_min_mm", c.tubercle_drop_min},
                    {"tubercle_separation_min_mm", c.tubercle_separation_min},
                    {"tubercle_separation_max_mm", c.tubercle_separation_max},
                    {"tubercle_separation_warn_max_mm", c.tubercle_separation_warn_max},
                    {"triangle_min_angle_deg", degrees(c.triangle_min_angle)},
                    {"hip_midline_min_mm", c.hip_midline_min},
                    {"hip_midline_max_mm", c.hip_midline_max},
                    {"hip_midline_warn_min_mm", c.hip_midline_warn_min},
                    {"hip_midline_warn_max_mm", c.hip_midline_warn_max},
                    {"hip_anterior_warn_max_mm", c.hip_anterior_warn_max}}}};
  return j.dump();
}

Result<SessionSetup> setup_from_json(const std::string& text, const std::string& where) {
  try {
    const json j = parse(text);
    object(j, "");
    SessionSetup s;
    NavigationParams& n = s.navigation;
    if (const json* v = find(j, "", "side")) n.side = side_from(*v, "side");
    n.max_age_ms = number_or(j, "", "max_age_ms", n.max_age_ms);
    n.max_skew_ms = number_or(j, "", "max_skew_ms", n.max_skew_ms);
    if (n.max_age_ms <= 0) throw FieldError{"max_age_ms", "must be > 0"};
    if (n.max_skew_ms < 0) throw FieldError{"max_skew_ms", "must be >= 0"};
    n.final_window_ms = number_or(j, "", "final_window_ms", n.final_window_ms);
    n.final_still_deg = number_or(j, "", "final_still_deg", n.final_still_deg);
    if (n.final_window_ms < 0) throw FieldError{"final_window_ms", "must be >= 0"};
    if (!(n.final_still_deg > 0)) throw FieldError{"final_still_deg", "must be > 0"};
    if (const json* v = find(j, "", "cup_axis_in_impactor")) {
      n.cup_axis_in_impactor = vec3(*v, "cup_axis_in_impactor");
      if (n.cup_axis_in_impactor.norm() < 1e-9) {
        throw FieldError{"cup_axis_in_impactor", "must not be zero"};
      }
    }
    if (const json* z = find(j, "", "safe_zone")) {
      n.zone.inclination =
          radians(number_or(*z, "safe_zone", "inclination_deg", degrees(n.zone.inclination)));
      n.zone.inclination_tolerance = radians(number_or(*z, "safe_zone", "inclination_tolerance_deg",
                                                       degrees(n.zone.inclination_tolerance)));
      n.zone.anteversion =
          radians(number_or(*z, "safe_zone", "anteversion_deg", degrees(n.zone.anteversion)));
      n.zone.anteversion_tolerance = radians(number_or(*z, "safe_zone", "anteversion_tolerance_deg",
                                                       degrees(n.zone.anteversion_tolerance)));
    }
    if (const json* t = find(j, "", "target")) {
      n.target.inclination = radians(
          number_or(*t, "target", "radiographic_inclination_deg", degrees(n.target.inclination)));
      n.target.anteversion = radians(
          number_or(*t, "target", "radiographic_anteversion_deg", degrees(n.target.anteversion)));
    }
    if (const json* v = find(j, "", "use_pointer")) s.use_pointer = boolean(*v, "use_pointer");
    s.max_pivot_rms = number_or(j, "", "max_pivot_rms_mm", s.max_pivot_rms);
    if (const json* c = find(j, "", "checks")) {
      LandmarkCheckParams& p = s.checks;
      const std::string f = "checks";
      p.inter_asis_min = number_or(*c, f, "inter_asis_min_mm", p.inter_asis_min);
      p.inter_asis_max = number_or(*c, f, "inter_asis_max_mm", p.inter_asis_max);
      p.inter_asis_warn_min = number_or(*c, f, "inter_asis_warn_min_mm", p.inter_asis_warn_min);
      p.inter_asis_warn_max = number_or(*c, f, "inter_asis_warn_max_mm", p.inter_asis_warn_max);
      p.symphysis_drop_min = number_or(*c, f, "symphysis_drop_min_mm", p.symphysis_drop_min);
      p.symphysis_drop_max = number_or(*c, f, "symphysis_drop_max_mm", p.symphysis_drop_max);
      p.symphysis_drop_warn_min =
          number_or(*c, f, "symphysis_drop_warn_min_mm", p.symphysis_drop_warn_min);
      p.symphysis_drop_warn_max =
          number_or(*c, f, "symphysis_drop_warn_max_mm", p.symphysis_drop_warn_max);
      p.midline_offset_max = number_or(*c, f, "midline_offset_max_mm", p.midline_offset_max);
      p.midline_offset_warn = number_or(*c, f, "midline_offset_warn_mm", p.midline_offset_warn);
      p.tubercle_drop_min = number_or(*c, f, "tubercle_drop_min_mm", p.tubercle_drop_min);
      p.tubercle_separation_min =
          number_or(*c, f, "tubercle_separation_min_mm", p.tubercle_separation_min);
      p.tubercle_separation_max =
          number_or(*c, f, "tubercle_separation_max_mm", p.tubercle_separation_max);
      p.tubercle_separation_warn_max =
          number_or(*c, f, "tubercle_separation_warn_max_mm", p.tubercle_separation_warn_max);
      p.triangle_min_angle =
          radians(number_or(*c, f, "triangle_min_angle_deg", degrees(p.triangle_min_angle)));
      p.hip_midline_min = number_or(*c, f, "hip_midline_min_mm", p.hip_midline_min);
      p.hip_midline_max = number_or(*c, f, "hip_midline_max_mm", p.hip_midline_max);
      p.hip_midline_warn_min = number_or(*c, f, "hip_midline_warn_min_mm", p.hip_midline_warn_min);
      p.hip_midline_warn_max = number_or(*c, f, "hip_midline_warn_max_mm", p.hip_midline_warn_max);
      p.hip_anterior_warn_max =
          number_or(*c, f, "hip_anterior_warn_max_mm", p.hip_anterior_warn_max);
    }
    return s;
  } catch (const FieldError& e) {
    return to_error(where, e);
  }
}

std::string tool_check_to_json(const ToolCheck& c) {
  json j = {{"reference", to_string(c.reference)}, {"impactor", to_string(c.impactor)}};
  if (c.pointer) j["pointer"] = to_string(*c.pointer);
  if (c.pivot) j["pivot"] = pivot_json(*c.pivot);
  return j.dump();
}

Result<ToolCheck> tool_check_from_json(const std::string& text, const std::string& where) {
  try {
    const json j = parse(text);
    ToolCheck c;
    c.reference = status_from(at(j, "", "reference"), "reference");
    c.impactor = status_from(at(j, "", "impactor"), "impactor");
    if (const json* v = find(j, "", "pointer")) c.pointer = status_from(*v, "pointer");
    if (const json* v = find(j, "", "pivot")) c.pivot = pivot_from(*v, "pivot");
    return c;
  } catch (const FieldError& e) {
    return to_error(where, e);
  }
}

std::string captured_landmark_to_json(const CapturedLandmark& c) {
  json j = still_json(c.period);
  j["landmark"] = landmark_name(c.landmark);
  return j.dump();
}

std::string registration_to_json(const Registration& r) {
  json captures = json::array();
  for (const CapturedLandmark& c : r.captures) {
    json cj = still_json(c.period);
    cj["landmark"] = landmark_name(c.landmark);
    captures.push_back(cj);
  }
  json findings = json::array();
  for (const Finding& f : r.check.findings) {
    findings.push_back({{"severity", f.severity == Severity::error ? "error" : "warning"},
                        {"code", f.code},
                        {"message", f.message}});
  }
  json derived = {{"valid", r.valid()},
                  {"pelvis_to_reference", geometry::to_row_major(r.frame.pelvis_to_reference)},
                  {"inter_asis_mm", r.check.inter_asis},
                  {"symphysis_drop_mm", r.check.symphysis_drop},
                  {"midline_offset_mm", r.check.midline_offset},
                  {"triangle_min_angle_deg", degrees(r.check.triangle_min_angle)},
                  {"findings", findings}};
  if (r.check.tubercle_separation) derived["tubercle_separation_mm"] = *r.check.tubercle_separation;
  if (r.check.hip_centre_in_pelvis) {
    derived["hip_centre_in_pelvis"] = to_json(*r.check.hip_centre_in_pelvis);
  }
  json j = {{"source", to_string(r.source)},
            {"landmarks", landmarks_json(r.landmarks)},
            {"captures", captures},
            {"derived", derived}};
  if (r.hip_centre) j["hip_centre"] = hip_json(*r.hip_centre);
  return j.dump();
}

Result<Registration> registration_from_json(const std::string& text, HipSide side,
                                            const LandmarkCheckParams& params,
                                            const std::string& where) {
  try {
    const json j = parse(text);
    const std::string source = string(at(j, "", "source"), "source");
    if (source != "digitised" && source != "plan") {
      throw FieldError{"source", "expected \"digitised\" or \"plan\""};
    }
    const json& lj = at(j, "", "landmarks");
    PelvicLandmarks l;
    l.asis_right = vec3(at(lj, "landmarks", "asis_right"), "landmarks.asis_right");
    l.asis_left = vec3(at(lj, "landmarks", "asis_left"), "landmarks.asis_left");
    for (Landmark k :
         {Landmark::pubic_tubercle_right, Landmark::pubic_tubercle_left, Landmark::symphysis}) {
      const std::string name(landmark_name(k));
      if (const json* v = find(lj, "landmarks", name)) l.set(k, vec3(*v, "landmarks." + name));
    }
    std::vector<CapturedLandmark> captures;
    if (const json* cs = find(j, "", "captures")) {
      if (!cs->is_array()) throw FieldError{"captures", "expected an array"};
      for (std::size_t i = 0; i < cs->size(); ++i) {
        const std::string f = "captures[" + std::to_string(i) + "]";
        const std::string name = string(at((*cs)[i], f, "landmark"), f + ".landmark");
        const auto which = landmark_from_name(name);
        if (!which) throw FieldError{f + ".landmark", "unknown landmark \"" + name + "\""};
        captures.push_back({*which, still_from((*cs)[i], f)});
      }
    }
    std::optional<HipCentre> hip;
    if (const json* h = find(j, "", "hip_centre")) hip = hip_from(*h, "hip_centre");
    Result<Registration> r =
        make_registration(source == "plan" ? LandmarkSource::plan : LandmarkSource::digitised, l,
                          std::move(captures), std::move(hip), side, params);
    if (!r) return fail(where + ": " + r.error());
    return r;
  } catch (const FieldError& e) {
    return to_error(where, e);
  }
}

std::string reading_to_json(const CupReading& r) {
  const json j = {{"frame", r.frame_index},
                  {"t_ms", r.t_ms},
                  {"axis_in_pelvis", to_json(r.axis_in_pelvis)},
                  {"centre_in_pelvis", to_json(r.centre_in_pelvis)},
                  {"radiographic_inclination_deg", degrees(r.angles.radiographic_inclination)},
                  {"radiographic_anteversion_deg", degrees(r.angles.radiographic_anteversion)},
                  {"operative_inclination_deg", degrees(r.angles.operative_inclination)},
                  {"operative_anteversion_deg", degrees(r.angles.operative_anteversion)},
                  {"anatomical_inclination_deg", degrees(r.angles.anatomical_inclination)},
                  {"anatomical_anteversion_deg", degrees(r.angles.anatomical_anteversion)},
                  {"in_safe_zone", r.in_safe_zone},
                  {"opens_laterally", r.opens_laterally},
                  {"deviation",
                   {{"inclination_deg", degrees(r.deviation.inclination)},
                    {"anteversion_deg", degrees(r.deviation.anteversion)},
                    {"axis_angle_deg", degrees(r.deviation.axis_angle)}}}};
  return j.dump();
}

Result<CupReading> reading_from_json(const std::string& text, const NavigationParams& params,
                                     const std::string& where) {
  try {
    const json j = parse(text);
    const Eigen::Vector3d axis = vec3(at(j, "", "axis_in_pelvis"), "axis_in_pelvis");
    if (axis.norm() < 1e-9) throw FieldError{"axis_in_pelvis", "must not be zero"};
    CupReading r =
        make_reading(axis, vec3(at(j, "", "centre_in_pelvis"), "centre_in_pelvis"), params);
    r.frame_index = static_cast<int>(integer(at(j, "", "frame"), "frame"));
    r.t_ms = number(at(j, "", "t_ms"), "t_ms");
    return r;
  } catch (const FieldError& e) {
    return to_error(where, e);
  }
}

}  // namespace tofnav::nav
