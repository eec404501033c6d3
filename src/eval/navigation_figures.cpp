#include "eval/navigation_figures.hpp"

#include "eval/json_fields.hpp"

namespace tofnav::eval {
namespace {

namespace jf = json_fields;
using nlohmann::ordered_json;

ordered_json angles(double inclination, double anteversion) {
  return {{"radiographic_inclination_deg", inclination},
          {"radiographic_anteversion_deg", anteversion}};
}

/// Reads the two radiographic angles of the object `key` of `j`.
Status read_angles(const nlohmann::json& j, const std::string& key, const std::string& where,
                   double& inclination, double& anteversion) {
  auto m = jf::member(j, key, where);
  if (!m) return m.take_error();
  auto i = jf::number(**m, "radiographic_inclination_deg", where + "." + key);
  if (!i) return i.take_error();
  auto a = jf::number(**m, "radiographic_anteversion_deg", where + "." + key);
  if (!a) return a.take_error();
  inclination = *i, anteversion = *a;
  return ok_status();
}

Status read_rms_max(const nlohmann::json& j, const std::string& key, const std::string& where,
                    double& rms, double& max) {
  auto m = jf::member(j, key, where);
  if (!m) return m.take_error();
  auto r = jf::number(**m, "rms", where + "." + key);
  if (!r) return r.take_error();
  auto x = jf::number(**m, "max", where + "." + key);
  if (!x) return x.take_error();
  rms = *r, max = *x;
  return ok_status();
}

Status read_counts(const nlohmann::json& j, const std::string& where, NavigationFigures& f) {
  for (auto [key, value] : {std::pair<const char*, int*>{"navigation_frames", &f.navigation_frames},
                            {"current_frames", &f.current_frames},
                            {"false_current_frames", &f.false_current_frames}}) {
    auto n = jf::integer(j, key, where);
    if (!n) return n.take_error();
    if (*n < 0 || *n > 100000000) return fail(where + "." + key + ": outside 0..100000000");
    *value = static_cast<int>(*n);
  }
  return ok_status();
}

/// A non-negative distance (mm) below 1e6, or an error naming it.
Result<double> distance_mm(const nlohmann::json& j, const std::string& key,
                           const std::string& where) {
  auto d = jf::number(j, key, where);
  if (!d) return d.take_error();
  if (*d < 0 || *d > 1e6) return fail(where + "." + key + ": outside 0..1e6 mm");
  return *d;
}

/// "landmarks" (absent: plan) and "registration_error_mm" (pointer jobs; optional).
Status read_registration(const nlohmann::json& j, const std::string& where, NavigationFigures& f) {
  if (j.contains("landmarks")) {
    auto l = jf::text(j, "landmarks", where);
    if (!l) return l.take_error();
    if (*l != "plan" && *l != "pointer")
      return fail(where + ".landmarks: '" + *l + "' is neither plan nor pointer");
    f.landmarks = *l;
  }
  if (!j.contains("registration_error_mm")) return ok_status();
  auto r = jf::member(j, "registration_error_mm", where);
  if (!r) return r.take_error();
  const std::string w = where + ".registration_error_mm";
  auto rms = distance_mm(**r, "landmarks_rms", w);
  if (!rms) return rms.take_error();
  auto max = distance_mm(**r, "landmarks_max", w);
  if (!max) return max.take_error();
  f.landmark_rms_mm = *rms, f.landmark_max_mm = *max;
  if ((*r)->contains("tip") && !(**r)["tip"].is_null()) {
    auto tip = distance_mm(**r, "tip", w);
    if (!tip) return tip.take_error();
    f.tip_error_mm = *tip;
  }
  return ok_status();
}

}  // namespace

ordered_json navigation_json(const NavigationFigures& f) {
  ordered_json j;
  j["target"] = angles(f.target_inclination_deg, f.target_anteversion_deg);
  if (f.landmarks != "plan") j["landmarks"] = f.landmarks;
  if (f.landmark_rms_mm && f.landmark_max_mm)
    j["registration_error_mm"] = {
        {"landmarks_rms", *f.landmark_rms_mm},
        {"landmarks_max", *f.landmark_max_mm},
        {"tip", f.tip_error_mm ? ordered_json(*f.tip_error_mm) : ordered_json()}};
  if (!f.finished()) {
    j["error"] = f.error;
    return j;
  }
  j["final"] = angles(f.final_inclination_deg, f.final_anteversion_deg);
  j["final_truth"] = angles(f.true_inclination_deg, f.true_anteversion_deg);
  j["final_error_deg"] = {{"radiographic_inclination", f.inclination_error_deg()},
                          {"radiographic_anteversion", f.anteversion_error_deg()}};
  j["navigation_error_deg"] = {{"radiographic_inclination",
                                {{"rms", f.rms_inclination_deg}, {"max", f.max_inclination_deg}}},
                               {"radiographic_anteversion",
                                {{"rms", f.rms_anteversion_deg}, {"max", f.max_anteversion_deg}}}};
  j["navigation_frames"] = f.navigation_frames;
  j["current_frames"] = f.current_frames;
  j["false_current_frames"] = f.false_current_frames;
  return j;
}

Result<NavigationFigures> parse_navigation(const nlohmann::json& j, const std::string& where) {
  NavigationFigures f;
  if (!j.is_object()) return fail(where + ": not a JSON object");
  if (Status s =
          read_angles(j, "target", where, f.target_inclination_deg, f.target_anteversion_deg);
      !s)
    return s.take_error();
  if (Status s = read_registration(j, where, f); !s) return s.take_error();
  if (j.contains("error")) {
    auto e = jf::text(j, "error", where);
    if (!e) return e.take_error();
    if (e->empty()) return fail(where + ".error: empty");
    f.error = *e;
    return f;
  }
  if (Status s = read_angles(j, "final", where, f.final_inclination_deg, f.final_anteversion_deg);
      !s)
    return s.take_error();
  if (Status s =
          read_angles(j, "final_truth", where, f.true_inclination_deg, f.true_anteversion_deg);
      !s)
    return s.take_error();
  auto errors = jf::member(j, "navigation_error_deg", where);
  if (!errors) return errors.take_error();
  const std::string w = where + ".navigation_error_deg";
  if (Status s = read_rms_max(**errors, "radiographic_inclination", w, f.rms_inclination_deg,
                              f.max_inclination_deg);
      !s)
    return s.take_error();
  if (Status s = read_rms_max(**errors, "radiographic_anteversion", w, f.rms_anteversion_deg,
                              f.max_anteversion_deg);
      !s)
    return s.take_error();
  if (Status s = read_counts(j, where, f); !s) return s.take_error();
  return f;
}

}  // namespace tofnav::eval
