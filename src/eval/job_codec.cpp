#include "eval/job_codec.hpp"

#include <fstream>
#include <sstream>

#include "core/json_text.hpp"
#include "eval/json_fields.hpp"

namespace tofnav::eval {
namespace {

namespace jf = json_fields;
namespace fs = std::filesystem;

// `lhs = *expr`, or return expr's error.
#define TOFNAV_EVAL_CAT2(a, b) a##b
#define TOFNAV_EVAL_CAT(a, b) TOFNAV_EVAL_CAT2(a, b)
#define TOFNAV_TAKE(lhs, expr)                                                                   \
  auto TOFNAV_EVAL_CAT(taken_, __LINE__) = (expr);                                               \
  if (!TOFNAV_EVAL_CAT(taken_, __LINE__)) return TOFNAV_EVAL_CAT(taken_, __LINE__).take_error(); \
  lhs = *TOFNAV_EVAL_CAT(taken_, __LINE__)

Result<FrameScore> parse_frame(const nlohmann::json& j, const std::string& where) {
  FrameScore f;
  std::int64_t index = 0;
  TOFNAV_TAKE(index, jf::integer(j, "index", where));
  if (index < 0 || index > 100000000) return fail(where + ".index: outside 0..100000000");
  f.index = static_cast<int>(index);
  std::string status;
  TOFNAV_TAKE(status, jf::text(j, "status", where));
  const auto s = track_status_from(status);
  if (!s) return fail(where + ".status: '" + status + "' is not tracking, unverified or lost");
  f.status = *s;
  auto estimate = jf::member(j, "estimate", where);
  if (!estimate) return estimate.take_error();
  TOFNAV_TAKE(f.estimate, jf::pose(**estimate, where + ".estimate"));
  auto truth = jf::member(j, "truth", where);
  if (!truth) return truth.take_error();
  if (!(*truth)->is_null()) {
    auto t = jf::pose(**truth, where + ".truth");
    if (!t) return t.take_error();
    f.truth = *t;
  }
  TOFNAV_TAKE(f.visible_fraction, jf::number(j, "visible_fraction", where));
  TOFNAV_TAKE(f.ms, jf::number(j, "ms", where));
  if (f.visible_fraction < 0 || f.visible_fraction > 1)
    return fail(where + ".visible_fraction: outside 0..1");
  return f;
}

Result<nlohmann::json> parse_document(std::string_view text, const std::string& origin) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded())
    return fail(origin + ": not valid JSON (" +
                (text.empty() ? std::string("empty file") : "truncated or damaged") + ")");
  if (!j.is_object()) return fail(origin + ": not a JSON object");
  auto format = jf::text(j, "format", origin);
  if (!format) return format.take_error();
  if (*format != "tofnav-eval-job")
    return fail(origin + ": format '" + *format + "' is not tofnav-eval-job");
  auto version = jf::integer(j, "version", origin);
  if (!version) return version.take_error();
  if (*version != 1) return fail(origin + ": version " + std::to_string(*version) + " unknown");
  return j;
}

}  // namespace

nlohmann::ordered_json job_spec_json(const JobSpec& s) {
  nlohmann::ordered_json j = {{"id", s.id},
                              {"experiment", s.experiment},
                              {"setting", s.setting},
                              {"x", s.x},
                              {"scene", s.scene},
                              {"preset", s.preset},
                              {"distance_mm", s.distance_mm},
                              {"occlusion", s.occlusion},
                              {"frames", s.frames},
                              {"seed", s.seed},
                              {"supersampling", s.supersampling},
                              {"artefacts", s.artefacts},
                              {"data_dir", s.data_dir.string()},
                              {"view_angle_deg", s.view_angle_deg},
                              {"resolution_scale", s.resolution_scale},
                              {"correction_frames", s.correction_frames},
                              {"turn_deg_s", s.turn_deg_s},
                              {"atlas_subject", s.atlas_subject},
                              {"navigate", s.navigate}};
  if (!s.dataset.empty()) j["dataset"] = s.dataset;  // simulated jobs' specs as before
  if (s.navigate) j["landmarks"] = s.landmarks;
  return j;
}

Result<JobSpec> parse_job_spec(const nlohmann::json& j, const std::string& where) {
  JobSpec s;
  std::int64_t frames = 0, seed = 0, supersampling = 0, correction = 0, subject = 0;
  std::string data_dir;
  TOFNAV_TAKE(s.id, jf::text(j, "id", where));
  TOFNAV_TAKE(s.experiment, jf::text(j, "experiment", where));
  TOFNAV_TAKE(s.setting, jf::text(j, "setting", where));
  TOFNAV_TAKE(s.x, jf::number(j, "x", where));
  TOFNAV_TAKE(s.scene, jf::text(j, "scene", where));
  TOFNAV_TAKE(s.preset, jf::text(j, "preset", where));
  TOFNAV_TAKE(s.distance_mm, jf::number(j, "distance_mm", where));
  TOFNAV_TAKE(s.occlusion, jf::number(j, "occlusion", where));
  TOFNAV_TAKE(frames, jf::integer(j, "frames", where));
  TOFNAV_TAKE(seed, jf::integer(j, "seed", where));
  TOFNAV_TAKE(supersampling, jf::integer(j, "supersampling", where));
  TOFNAV_TAKE(s.artefacts, jf::text(j, "artefacts", where));
  TOFNAV_TAKE(data_dir, jf::text(j, "data_dir", where));
  TOFNAV_TAKE(s.view_angle_deg, jf::number(j, "view_angle_deg", where));
  TOFNAV_TAKE(s.resolution_scale, jf::number(j, "resolution_scale", where));
  TOFNAV_TAKE(correction, jf::integer(j, "correction_frames", where));
  TOFNAV_TAKE(s.turn_deg_s, jf::number(j, "turn_deg_s", where));
  TOFNAV_TAKE(subject, jf::integer(j, "atlas_subject", where));
  TOFNAV_TAKE(s.navigate, jf::boolean(j, "navigate", where));
  if (j.contains("dataset")) {  // absent in plans and results before the `real` experiment
    TOFNAV_TAKE(s.dataset, jf::text(j, "dataset", where));
  }
  if (j.contains("landmarks")) {  // absent in plans before the pointer's phantom study
    TOFNAV_TAKE(s.landmarks, jf::text(j, "landmarks", where));
  }
  if (s.landmarks != "plan" && s.landmarks != "pointer")
    return fail(where + ".landmarks: '" + s.landmarks + "' is neither plan nor pointer");
  if (s.dataset.find_first_of("/\\") != std::string::npos || s.dataset.starts_with("."))
    return fail(where + ".dataset: '" + s.dataset + "' is not a folder name");
  if (subject < 1 || subject > 999) return fail(where + ".atlas_subject: outside 1..999");
  s.atlas_subject = static_cast<int>(subject);
  if (s.turn_deg_s < 0 || s.turn_deg_s > 3600) return fail(where + ".turn_deg_s: outside 0..3600");
  if (correction < 0 || correction > 10000)
    return fail(where + ".correction_frames: outside 0..10000");
  s.correction_frames = static_cast<int>(correction);
  if (frames < 1 || frames > 100000) return fail(where + ".frames: outside 1..100000");
  if (seed < 0) return fail(where + ".seed: negative");
  if (supersampling < 1 || supersampling > 16) return fail(where + ".supersampling: outside 1..16");
  if (s.id.empty() || s.id.find_first_of("/\\") != std::string::npos || s.id[0] == '.')
    return fail(where + ".id: '" + s.id + "' is not a folder name");
  s.frames = static_cast<int>(frames);
  s.seed = static_cast<std::uint64_t>(seed);
  s.supersampling = static_cast<int>(supersampling);
  s.data_dir = data_dir;
  return s;
}

std::string job_result_json(const JobResult& r) {
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const FrameScore& f : r.frames) {
    frames.push_back({{"index", f.index},
                      {"status", std::string(to_string(f.status))},
                      {"estimate", jf::row_major(f.estimate)},
                      {"truth", f.truth ? nlohmann::ordered_json(jf::row_major(*f.truth))
                                        : nlohmann::ordered_json()},
                      {"visible_fraction", f.visible_fraction},
                      {"ms", f.ms}});
  }
  nlohmann::ordered_json j = {{"format", "tofnav-eval-job"}, {"version", 1},
                              {"plan", r.plan_id},           {"job", job_spec_json(r.spec)},
                              {"frames", std::move(frames)}, {"report", r.report}};
  if (r.navigation) j["navigation"] = navigation_json(*r.navigation);
  if (r.real) j["real"] = real_json(*r.real);
  return json_text(j, 1) + "\n";
}

Result<JobResult> parse_job_result(std::string_view text, const std::string& origin) {
  auto doc = parse_document(text, origin);
  if (!doc) return doc.take_error();
  const nlohmann::json& j = *doc;
  JobResult r;
  TOFNAV_TAKE(r.plan_id, jf::text(j, "plan", origin));
  auto job = jf::member(j, "job", origin);
  if (!job) return job.take_error();
  TOFNAV_TAKE(r.spec, parse_job_spec(**job, origin + ": job"));
  auto frames = jf::member(j, "frames", origin);
  if (!frames) return frames.take_error();
  if (!(*frames)->is_array()) return fail(origin + ": frames: not an array");
  for (std::size_t i = 0; i < (*frames)->size(); ++i) {
    auto f = parse_frame((**frames)[i], origin + ": frames[" + std::to_string(i) + "]");
    if (!f) return f.take_error();
    r.frames.push_back(*f);
  }
  auto report = jf::member(j, "report", origin);
  if (!report) return report.take_error();
  if (!(*report)->is_object()) return fail(origin + ": report: not an object");
  r.report = **report;
  if (j.contains("navigation")) {
    TOFNAV_TAKE(r.navigation, parse_navigation(j["navigation"], origin + ": navigation"));
  }
  if (j.contains("real")) {
    TOFNAV_TAKE(r.real, parse_real(j["real"], origin + ": real"));
  }
  return r;
}

Result<JobResult> read_job_result(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path.string() + ": cannot open (job not run, or failed)");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_job_result(text.str(), path.string());
}

Status write_job_result(const JobResult& result, const fs::path& path) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << job_result_json(result);
    out.close();
    if (!out) return fail(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return fail(path.string() + ": cannot rename into place: " + ec.message());
  return ok_status();
}

}  // namespace tofnav::eval

#undef TOFNAV_TAKE
#undef TOFNAV_EVAL_CAT
#undef TOFNAV_EVAL_CAT2
