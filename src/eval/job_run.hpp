#pragma once
// Runs one job of an experiment in this process: its scene simulated frame by frame, every
// frame through pipeline::Pipeline with what `tofnav track` uses by default (the built-in
// pelvic-drf, femoral-drf and pointer with pelvic-drf the reference, the built-in impactor
// model, the default tracker parameters), scored by track_tally.hpp.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.hpp"
#include "eval/experiment.hpp"
#include "eval/navigation_figures.hpp"
#include "eval/real_figures.hpp"
#include "eval/track_tally.hpp"
#include "sim/simulator.hpp"

namespace tofnav::eval {

struct JobOutcome {
  /// Every frame's score kept: the seeds of a setting are scored together (merge.hpp).
  TrackTally tally = [] {
    TrackTally t;
    t.keep_scores = true;
    return t;
  }();
  nlohmann::ordered_json report;                ///< exactly what `tofnav track --report` writes
  std::optional<NavigationFigures> navigation;  ///< navigation jobs (navigation_job.hpp)
  std::optional<RealFigures> real;              ///< real-dataset jobs (real_dataset.hpp)
};

/// The job's simulated source: its scene request, the scene changed as the spec says (view
/// angle), the preset's resolution scaled. Colour is off (the tracker does not need it).
Result<std::unique_ptr<sim::SimulatedSource>> job_source(const JobSpec& spec);

/// The job's frames: job_source, through the distance correction when the spec asks for one.
Result<std::unique_ptr<sensor::FrameSource>> job_frames(const JobSpec& spec);

/// The pipeline of a job over `info`: the built-in marker tools `tools` (pelvic-drf the
/// reference), the built-in impactor model, the default parameters.
Result<pipeline::Pipeline> job_pipeline(const sensor::SourceInfo& info,
                                        const std::vector<std::string>& tools);

/// The job run; `progress(done, total)` after every frame, when given. A navigation job
/// (JobSpec::navigate) keeps its journal in `folder` (navigation_job.hpp), which it needs. A
/// real-dataset job (JobSpec::dataset) measures its dataset and has no frames; a dataset it
/// cannot measure (folder missing) is kept in RealFigures::error, not returned as an error.
Result<JobOutcome> run_job(const JobSpec& spec,
                           const std::function<void(int, int)>& progress = nullptr,
                           const std::filesystem::path& folder = {});

}  // namespace tofnav::eval
