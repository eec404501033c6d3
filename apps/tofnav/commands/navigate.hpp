#pragma once
// `tofnav navigate` as a function, so that `tofnav demo` runs exactly the same workflow.

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <filesystem>

#include <nlohmann/json_fwd.hpp>

#include "commands/live_source_options.hpp"
#include "commands/tool_setup.hpp"
#include "json_output.hpp"

#include "nav/cup_angles.hpp"
#include "pipeline/navigation_run.hpp"
#include "pipeline/pipeline.hpp"

namespace tofnav::sensor {
class FrameSource;
struct SourceInfo;
}  // namespace tofnav::sensor

namespace tofnav::app {

struct NavigateOptions {
  std::string dir;      ///< recording folder
  std::string session;  ///< journal; default <dir>/navigation/session.db
  std::string report;   ///< report folder; default beside the journal
  std::string side;     ///< right | left; default from the recording
  std::optional<double> target_inclination, target_anteversion;  ///< degrees
  std::vector<std::string> tools;  ///< marker geometry files; default the built-ins
  std::string reference = "pelvic-drf";
  std::string pointer = "pointer";
  std::string plan;            ///< landmarks from a plan JSON instead of the pointer
  std::string model;           ///< impactor mesh; default the recording's / built-in
  ModelOptions model_options;  ///< --model-units, --model-frame
  std::string calibration;  ///< rig calibration JSON (`tofnav calibrate`): rig + depth correction
  std::string params;       ///< instrument tracker parameters JSON (`tofnav params`)
  JsonOutput json;          ///< --json (stdout) / --json-out FILE: per-frame objects, summary last
  std::shared_ptr<JsonWriter> json_writer;  ///< opened from `json` before the run
  bool resume = false;
  bool quiet = false;      ///< no per-frame lines (demo)
  LiveSourceOptions live;  ///< how a live source (igtl://...) ends
};

/// Runs the workflow; prints per-frame lines and the final summary (JSON last line with
/// `json`). Returns the exit code; throws CommandError for failures the user must read.
int run_navigate(const NavigateOptions& options);

/// The same on a source already open (`tofnav demo`: the simulation, recorded into
/// `options.dir` as it is navigated; `options.calibration` is not applied). `metadata` is
/// what a simulated recording's simulation.json holds under "metadata" (side, target; an
/// empty object for none).
int run_navigate(const NavigateOptions& options, sensor::FrameSource& source,
                 const nlohmann::json& metadata);

/// The pipeline and the journaled workflow `navigate` runs, set up from its options (`serve`
/// runs the same; `detect_on_worker` for a live source).
struct NavigationSetup {
  pipeline::Pipeline pipeline;
  pipeline::NavigationRun run;
  std::filesystem::path session, report;
  std::string side;
};
NavigationSetup prepare_navigation(const NavigateOptions& options, const sensor::SourceInfo& info,
                                   const nlohmann::json& metadata, bool detect_on_worker);
/// One frame's line: JSON (`options.json_writer`) and/or text (stdout, unless --json).
void print_navigation_frame(const NavigateOptions& options,
                            const pipeline::NavigationFrameReport& frame);
/// Finishes the run (final record, report) and prints the summary; `extra` fields (an object)
/// are added to the JSON summary. Throws CommandError when the run cannot finish.
void print_navigation_summary(const NavigateOptions& options, NavigationSetup& setup,
                              double seconds, const nlohmann::json& extra);
/// `navigate --json`'s per-frame object and its angle block.
nlohmann::json navigation_frame_json(const pipeline::NavigationFrameReport& frame);
nlohmann::json cup_angles_json(const nav::CupAngles& angles);
/// simulation.json beside a simulated recording: its "metadata" (side, target), {} if none.
nlohmann::json simulation_metadata(const std::filesystem::path& dir);

}  // namespace tofnav::app
