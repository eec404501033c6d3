#pragma once
// `tofnav navigate` as a function, so that `tofnav demo` runs exactly the same workflow.

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace tofnav::sensor {
class FrameSource;
}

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
  std::string plan;         ///< landmarks from a plan JSON instead of the pointer
  std::string model;        ///< impactor mesh; default the recording's / built-in
  std::string calibration;  ///< rig calibration JSON (`tofnav calibrate`): rig + depth correction
  std::string params;       ///< instrument tracker parameters JSON (`tofnav params`)
  bool json = false;
  bool resume = false;
  bool quiet = false;  ///< no per-frame lines (demo)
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

}  // namespace tofnav::app
