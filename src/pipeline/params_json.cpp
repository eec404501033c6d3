#include "pipeline/params_json.hpp"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/json_fields.hpp"
#include "core/json_text.hpp"

namespace tofnav::pipeline {
namespace {

using Ref = std::variant<double*, int*, bool*, std::uint64_t*>;

/// One field: its dotted path ("noisy.confirm.frames") and where it lives.
struct Field {
  std::string path;
  Ref ref;
};

class Fields {
 public:
  explicit Fields(pose::TrackerParams& p) { tracker(p); }
  explicit Fields(pose::CloudMatchParams& p) { cloud_match(p); }
  explicit Fields(PipelineParams& p) {
    tracker(p.pose);
    anchor("drf_anchor", p.drf_anchor);
    background("background", p.background);
  }
  const std::vector<Field>& all() const { return fields_; }

 private:
  template <class T>
  void add(const std::string& group, const char* name, T& value) {
    fields_.push_back({group.empty() ? name : group + "." + name, Ref(&value)});
  }
  void normals(const std::string& g, pose::NormalParams& p) {
    add(g, "radius_px", p.radius_px);
    add(g, "radius_mm", p.radius_mm);
    add(g, "max_radius_px", p.max_radius_px);
    add(g, "gap_mm", p.gap_mm);
    add(g, "gap_slope", p.gap_slope);
    add(g, "min_neighbours", p.min_neighbours);
    add(g, "max_curvature", p.max_curvature);
  }
  void detector(const std::string& g, pose::DetectorParams& p) {
    add(g, "iterations", p.iterations);
    add(g, "quick_points", p.quick_points);
    add(g, "quick_tolerance_scale", p.quick_tolerance_scale);
    add(g, "quick_keep_share", p.quick_keep_share);
    add(g, "candidates", p.candidates);
    add(g, "distinct_mm", p.distinct_mm);
    add(g, "distinct_deg", p.distinct_deg);
    add(g, "seed", p.seed);
    add(g, "early_exit_every", p.early_exit_every);
    add(g, "early_exit_score", p.early_exit_score);
    add(g, "give_up_iterations", p.give_up_iterations);
    add(g, "give_up_rank", p.give_up_rank);
    add(g, "give_up_keep_share", p.give_up_keep_share);
    add(g, "second_point_tries", p.second_point_tries);
    add(g, "max_pairs_per_bucket", p.max_pairs_per_bucket);
    add(g, "skip_flat_below_share", p.skip_flat_below_share);
    add(g, "edge_preference", p.edge_preference);
    add(g, "edge_radius_frac", p.edge_radius_frac);
    add(g, "max_depth_mm", p.max_depth_mm);
    add(g, "flat_tolerance_mm", p.flat_tolerance_mm);
    add(g, "confirm_iterations", p.confirm_iterations);
  }
  void icp(const std::string& g, pose::IcpParams& p) {
    add(g, "max_iterations", p.max_iterations);
    add(g, "initial_gate_mm", p.initial_gate_mm);
    add(g, "min_gate_mm", p.min_gate_mm);
    add(g, "search_radius_px", p.search_radius_px);
    add(g, "converged_mm", p.converged_mm);
    add(g, "damping", p.damping);
    add(g, "min_inliers", p.min_inliers);
    add(g, "self_occlusion", p.self_occlusion);
    add(g, "free_space_reach_px", p.free_space_reach_px);
    add(g, "free_space_band", p.free_space_band);
  }
  void verify(const std::string& g, pose::VerifyParams& p) {
    add(g, "tolerance_mm", p.tolerance_mm);
    add(g, "tolerance_rel", p.tolerance_rel);
    add(g, "max_normal_cos", p.max_normal_cos);
    add(g, "min_normal_agreement", p.min_normal_agreement);
    add(g, "normal_baseline_mm", p.normal_baseline_mm);
    add(g, "contour_cos", p.contour_cos);
    add(g, "contour_offset_px", p.contour_offset_px);
    add(g, "contour_margin", p.contour_margin);
    add(g, "self_occlusion", p.self_occlusion);
    add(g, "discontinuity_neutral", p.discontinuity_neutral);
    add(g, "grazing_cos", p.grazing_cos);
  }
  void accept(const std::string& g, pose::AcceptParams& p) {
    add(g, "min_facing_share", p.min_facing_share);
    add(g, "min_support_share", p.min_support_share);
    add(g, "max_violation_share", p.max_violation_share);
    add(g, "max_raw_violation_share", p.max_raw_violation_share);
    add(g, "min_contour_share", p.min_contour_share);
    add(g, "min_contour_points", p.min_contour_points);
    add(g, "min_normal_spread", p.min_normal_spread);
    add(g, "max_rms_mm", p.max_rms_mm);
    add(g, "max_misaligned_share", p.max_misaligned_share);
    add(g, "min_score", p.min_score);
    const std::string a = g + ".anchor";
    add(a, "min_score", p.anchor.min_score);
    add(a, "min_support", p.anchor.min_support);
    add(a, "min_facing", p.anchor.min_facing);
    add(a, "min_occluded", p.anchor.min_occluded);
    add(a, "hidden_max_near", p.anchor.hidden_max_near);
    add(a, "hidden_max_violation", p.anchor.hidden_max_violation);
    add(a, "hidden_min_score", p.anchor.hidden_min_score);
    add(a, "hidden_min_contour", p.anchor.hidden_min_contour);
  }
  void denoise(const std::string& g, pose::DenoiseParams& p) {
    add(g, "radius_px", p.radius_px);
    add(g, "spatial_sigma_px", p.spatial_sigma_px);
    add(g, "range_factor", p.range_factor);
  }
  void noisy_prepare(const std::string& g, pose::NoisyParams& p) {
    add(g, "above_mm", p.above_mm);
    add(g + ".temporal", "frames", p.temporal.frames);
    add(g + ".temporal", "pixel_gate", p.temporal.pixel_gate);
    add(g + ".temporal", "local_gate", p.temporal.local_gate);
    add(g + ".temporal", "max_gap_ms", p.temporal.max_gap_ms);
    denoise(g + ".denoise", p.denoise);
    denoise(g + ".denoise_averaged", p.denoise_averaged);
    add(g, "move_mixed_pixels", p.move_mixed_pixels);
    add(g + ".mixed", "min_jump_mm", p.mixed.min_jump_mm);
    add(g + ".mixed", "jump_noise", p.mixed.jump_noise);
    add(g + ".mixed", "clear_noise", p.mixed.clear_noise);
    add(g + ".mixed", "far_flat_share", p.mixed.far_flat_share);
  }
  void noisy(const std::string& g, pose::NoisyParams& p) {
    noisy_prepare(g, p);
    add(g, "icp_on_raw", p.icp_on_raw);
    add(g, "icp_on_averaged", p.icp_on_averaged);
    add(g, "free_space_reach_px", p.free_space_reach_px);
    add(g, "unmoved_fallback", p.unmoved_fallback);
    add(g, "min_score", p.min_score);
    add(g, "min_normal_spread", p.min_normal_spread);
    add(g, "tracked_anchor_min_score", p.tracked_anchor_min_score);
    add(g, "tracked_anchor_min_support", p.tracked_anchor_min_support);
    add(g, "detection_rounds", p.detection_rounds);
    add(g, "give_up_keep_share", p.give_up_keep_share);
    add(g, "grazing_cos", p.grazing_cos);
    const std::string c = g + ".confirm";
    add(c, "frames", p.confirm.frames);
    add(c, "min_score", p.confirm.min_score);
    add(c, "min_anchor_score", p.confirm.min_anchor_score);
    add(c, "min_anchor_support", p.confirm.min_anchor_support);
    add(c, "near_mm", p.confirm.near_mm);
    add(c, "near_deg", p.confirm.near_deg);
    const std::string s = g + ".slide";
    add(s, "enabled", p.slide.enabled);
    add(s, "on_candidates", p.slide.on_candidates);
    add(s, "candidate_iterations", p.slide.candidate_iterations);
    add(s, "range_mm", p.slide.range_mm);
    add(s, "step_mm", p.slide.step_mm);
    add(s, "min_gain", p.slide.min_gain);
    add(g, "focused_flip_search", p.focused_flip_search);
    add(g, "refuse_unverified_turn", p.refuse_unverified_turn);
  }
  void background(const std::string& g, BackgroundConfig& p) {
    add(g, "enabled", p.enabled);
    const std::string v = g + ".voxels";
    add(v, "voxel_mm", p.voxels.voxel_mm);
    add(v, "min_hits", p.voxels.min_hits);
    add(v, "min_hit_ratio", p.voxels.min_hit_ratio);
    add(v, "stride_px", p.voxels.stride_px);
    add(v, "count_window", p.voxels.count_window);
    add(v, "evict_after", p.voxels.evict_after);
    add(v, "start_frames", p.voxels.start_frames);
    add(v, "later_min_hits", p.voxels.later_min_hits);
    add(g, "learn_every", p.learn_every);
    add(g, "min_learnt", p.min_learnt);
    add(g, "instrument_margin_mm", p.instrument_margin_mm);
    add(g, "instrument_hold_ms", p.instrument_hold_ms);
    add(g, "min_foreground_share", p.min_foreground_share);
  }
  void anchor(const std::string& g, drf::AnchorCheckParams& p) {
    add(g, "enabled", p.enabled);
    add(g, "inner_radius_mm", p.inner_radius_mm);
    add(g, "outer_radius_mm", p.outer_radius_mm);
    add(g, "max_points", p.max_points);
    add(g, "normal_radius_mm", p.normal_radius_mm);
    add(g, "min_points", p.min_points);
    add(g, "gate_mm", p.gate_mm);
    add(g, "damping", p.damping);
    add(g, "baseline_frames", p.baseline_frames);
    add(g, "smooth_frames", p.smooth_frames);
    add(g, "moved_mm", p.moved_mm);
    add(g, "moved_deg", p.moved_deg);
    add(g, "suspect_mm", p.suspect_mm);
    add(g, "suspect_deg", p.suspect_deg);
    add(g, "doubt_after_jump_frames", p.doubt_after_jump_frames);
    add(g, "jump_mm", p.jump_mm);
    add(g, "jump_deg", p.jump_deg);
    add(g, "confirm_frames", p.confirm_frames);
    add(g, "recapture_after_frames", p.recapture_after_frames);
  }
  void tracker(pose::TrackerParams& p) {
    normals("normals", p.normals);
    detector("detector", p.detector);
    icp("icp", p.icp);
    verify("verify", p.verify);
    add("tolerance", "rms_factor", p.tolerance.rms_factor);
    add("tolerance", "normal_baseline", p.tolerance.normal_baseline);
    accept("accept", p.accept);
    add("track", "max_step_mm", p.track.max_step_mm);
    add("track", "max_step_deg", p.track.max_step_deg);
    add("", "detection_rounds", p.detection_rounds);
    add("", "full_search_within_ms", p.full_search_within_ms);
    add("", "recent_detection_rounds", p.recent_detection_rounds);
    add("", "max_depth_mm", p.max_depth_mm);
    add("flip", "check_every", p.flip.check_every);
    add("flip", "max_ratio", p.flip.max_ratio);
    add("flip", "switch_ratio", p.flip.switch_ratio);
    add("flip", "max_tracked_ratio", p.flip.max_tracked_ratio);
    noisy("noisy", p.noisy);
  }
  void model(const std::string& g, pose::ModelParams& p) {
    add(g, "sample_step_mm", p.sample_step_mm);
    add(g, "pair_min_frac", p.pair_min_frac);
    add(g, "pair_max_frac", p.pair_max_frac);
    add(g, "angle_step_deg", p.angle_step_deg);
    add(g, "distance_step_mm", p.distance_step_mm);
    add(g, "verify_step_mm", p.verify_step_mm);
    add(g, "symmetric_about_z", p.symmetric_about_z);
    add(g, "flat_radius_frac", p.flat_radius_frac);
    add(g, "symmetric_slice_steps", p.symmetric_slice_steps);
    add(g, "anchor_radius_frac", p.anchor_radius_frac);
  }
  void unorganized(const std::string& g, pose::UnorganizedParams& p) {
    add(g, "first_points", p.first_points);
    add(g, "block_points", p.block_points);
    add(g, "early_exit_after", p.early_exit_after);
    add(g, "early_exit_share", p.early_exit_share);
    add(g, "second_points", p.second_points);
    add(g, "max_pairs_per_bucket", p.max_pairs_per_bucket);
    add(g, "quick_points", p.quick_points);
    add(g, "quick_min_share", p.quick_min_share);
    add(g, "glance_points", p.glance_points);
    add(g, "glance_min_supported", p.glance_min_supported);
    add(g, "medium_points", p.medium_points);
    add(g, "medium_share_of_best", p.medium_share_of_best);
    add(g, "support_tolerance", p.support_tolerance);
    add(g, "min_normal_cos", p.min_normal_cos);
    add(g, "free_space_tolerance", p.free_space_tolerance);
    add(g, "max_violation", p.max_violation);
    add(g, "candidates", p.candidates);
    add(g, "distinct_mm", p.distinct_mm);
    add(g, "distinct_deg", p.distinct_deg);
    add(g, "inlier_mm", p.inlier_mm);
    add(g, "min_facing_share", p.min_facing_share);
    add(g, "seed", p.seed);
    const std::string i = g + ".icp";
    add(i, "max_iterations", p.icp.max_iterations);
    add(i, "initial_gate_mm", p.icp.initial_gate_mm);
    add(i, "min_gate_mm", p.icp.min_gate_mm);
    add(i, "converged_mm", p.icp.converged_mm);
    add(i, "min_inliers", p.icp.min_inliers);
    add(i, "point_to_point", p.icp.point_to_point);
    add(i, "facing_only", p.icp.facing_only);
  }
  // The viewpoint is the command's (--viewpoint), not a parameter.
  void cloud_match(pose::CloudMatchParams& p) {
    model("model", p.model);
    add("", "verify_step_factor", p.verify_step_factor);
    unorganized("detect", p.detect);
    add("", "scene_normal_radius_mm", p.scene_normal_radius_mm);
    add("", "use_cloud_normals", p.use_cloud_normals);
  }
  std::vector<Field> fields_;
};

/// The JSON pointer of a dotted path ("a.b" -> "/a/b").
nlohmann::ordered_json::json_pointer pointer(const std::string& path) {
  std::string p = "/" + path;
  for (char& c : p)
    if (c == '.') c = '/';
  return nlohmann::ordered_json::json_pointer(p);
}

/// The field's value from `f`, or why it cannot be.
Status assign(const Field& field, const json::Field& f) {
  if (const auto b = std::get_if<bool*>(&field.ref)) {
    auto v = json::boolean(f);
    if (!v) return v.take_error();
    **b = *v;
  } else if (const auto d = std::get_if<double*>(&field.ref)) {
    auto v = json::number(f);
    if (!v) return v.take_error();
    **d = *v;
  } else if (const auto i = std::get_if<int*>(&field.ref)) {
    auto v = json::int_in(f, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    if (!v) return v.take_error();
    **i = *v;
  } else if (const auto u = std::get_if<std::uint64_t*>(&field.ref)) {
    auto v = json::unsigned_integer(f);
    if (!v) return v.take_error();
    **u = *v;
  }
  return ok_status();
}

/// The names one level below `prefix` ("icp" -> max_iterations, initial_gate_mm, ...).
std::vector<std::string> children(const Fields& fields, const std::string& prefix) {
  std::vector<std::string> out;
  const std::string head = prefix.empty() ? "" : prefix + ".";
  for (const Field& f : fields.all()) {
    if (f.path.rfind(head, 0) != 0) continue;
    std::string rest = f.path.substr(head.size());
    rest = rest.substr(0, rest.find('.'));
    if (std::find(out.begin(), out.end(), rest) == out.end()) out.push_back(rest);
  }
  return out;
}

/// Every member of the object `group` (at `prefix`) against the fields, by dotted path.
Status apply(const json::Field& group, const std::string& prefix, const Fields& fields) {
  if (auto o = json::object(group); !o) return o.take_error();
  if (Status s = json::only_keys(group, children(fields, prefix)); !s) return s;
  for (const auto& item : group.value->items()) {
    const std::string path = prefix.empty() ? item.key() : prefix + "." + item.key();
    const json::Field member = group.at(item.key());
    const auto field = std::find_if(fields.all().begin(), fields.all().end(),
                                    [&](const Field& f) { return f.path == path; });
    Status s = field != fields.all().end() ? assign(*field, member) : apply(member, path, fields);
    if (!s) return s;
  }
  return ok_status();
}

/// Every field of `params` as JSON.
template <class Params>
std::string params_json(const Params& params) {
  Params copy = params;
  const Fields fields(copy);
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const Field& f : fields.all()) {
    std::visit([&](auto* v) { j[pointer(f.path)] = *v; }, f.ref);
  }
  return json_text(j, 2) + "\n";
}

/// `base` with the fields of the JSON `text`.
template <class Params>
Result<Params> parse_params(std::string_view text, std::string_view source, const Params& base) {
  auto j = json::parse(text, std::string(source));
  if (!j) return j.take_error();
  Params out = base;
  const Fields fields(out);
  if (Status s = apply(json::root(*j, std::string(source)), "", fields); !s) return s.take_error();
  return out;
}

/// The text of `path`, or why it cannot be read.
Result<std::string> read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::string tracker_params_json(const pose::TrackerParams& params) {
  return params_json(params);
}

Result<pose::TrackerParams> parse_tracker_params(std::string_view text, std::string_view source,
                                                 const pose::TrackerParams& base) {
  return parse_params(text, source, base);
}

Result<pose::TrackerParams> load_tracker_params(const std::filesystem::path& path,
                                                const pose::TrackerParams& base) {
  Result<std::string> text = read_text(path);
  if (!text) return fail(text.error());
  return parse_tracker_params(*text, path.string(), base);
}

std::string pipeline_params_json(const PipelineParams& params) {
  return params_json(params);
}

Result<PipelineParams> parse_pipeline_params(std::string_view text, std::string_view source,
                                             const PipelineParams& base) {
  auto p = parse_params(text, source, base);
  if (!p) return p;
  if (Status s = validate(p->background); !s) return fail(std::string(source) + ": " + s.error());
  return p;
}

Result<PipelineParams> load_pipeline_params(const std::filesystem::path& path,
                                            const PipelineParams& base) {
  Result<std::string> text = read_text(path);
  if (!text) return fail(text.error());
  return parse_pipeline_params(*text, path.string(), base);
}

std::string cloud_match_params_json(const pose::CloudMatchParams& params) {
  return params_json(params);
}

Result<pose::CloudMatchParams> parse_cloud_match_params(std::string_view text,
                                                        std::string_view source,
                                                        const pose::CloudMatchParams& base) {
  return parse_params(text, source, base);
}

Result<pose::CloudMatchParams> load_cloud_match_params(const std::filesystem::path& path,
                                                       const pose::CloudMatchParams& base) {
  Result<std::string> text = read_text(path);
  if (!text) return fail(text.error());
  return parse_cloud_match_params(*text, path.string(), base);
}

}  // namespace tofnav::pipeline
