#pragma once
// pose::TrackerParams (and pose::CloudMatchParams) as JSON, at the edge (the pose module does no
// I/O): every field, nested as the struct's groups (`{"icp": {"max_iterations": 30, ...}, "noisy":
// {"confirm": ...}}`). A file may give any part; the rest keeps the defaults (or `base`). Unknown
// keys, wrong types, integers out of range and numbers that are not finite are refused, naming the
// file and the key ("params.json: icp.max_iterationz: unknown field (known: ...)"). Not in the
// JSON: the detector's callbacks (DetectorParams::accept / adjust) and IcpParams::locked_direction,
// which the tracker sets per call.

#include <filesystem>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "drf/anchor_check.hpp"
#include "pipeline/pipeline.hpp"
#include "pose/cloud_match.hpp"
#include "pose/tracker_params.hpp"

namespace tofnav::pipeline {

/// Every field of `params`, pretty-printed (2-space indent), in the struct's order.
std::string tracker_params_json(const pose::TrackerParams& params);

/// `base` with the fields `text` gives; `source` names the text in errors (a file name).
Result<pose::TrackerParams> parse_tracker_params(std::string_view text, std::string_view source,
                                                 const pose::TrackerParams& base = {});

/// parse_tracker_params of a file.
Result<pose::TrackerParams> load_tracker_params(const std::filesystem::path& path,
                                                const pose::TrackerParams& base = {});

/// What `--params FILE` of track, navigate and serve sets: the instrument tracker's fields at the
/// top level (as tracker_params_json), the check of the DRF on the bone under "drf_anchor"
/// (`{"drf_anchor": {"moved_mm": 2.5}}`) and the static background under "background"
/// (`{"background": {"instrument_hold_ms": 500, "voxels": {"voxel_mm": 8}}}`; all but
/// voxels.max_voxels).
struct PipelineParams {
  pose::TrackerParams pose;
  drf::AnchorCheckParams drf_anchor;
  BackgroundConfig background;
};
std::string pipeline_params_json(const PipelineParams& params);
Result<PipelineParams> parse_pipeline_params(std::string_view text, std::string_view source,
                                             const PipelineParams& base = {});
Result<PipelineParams> load_pipeline_params(const std::filesystem::path& path,
                                            const PipelineParams& base = {});

/// pose::CloudMatchParams (`tofnav match --params`) the same way: every field but the
/// viewpoint (the command's --viewpoint), nested as its groups (`model`, `detect`,
/// `detect.icp`).
std::string cloud_match_params_json(const pose::CloudMatchParams& params);
Result<pose::CloudMatchParams> parse_cloud_match_params(std::string_view text,
                                                        std::string_view source,
                                                        const pose::CloudMatchParams& base = {});
Result<pose::CloudMatchParams> load_cloud_match_params(const std::filesystem::path& path,
                                                       const pose::CloudMatchParams& base = {});

}  // namespace tofnav::pipeline
