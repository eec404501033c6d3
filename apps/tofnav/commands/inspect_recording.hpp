#pragma once
// `tofnav inspect DIR`: what a recording (or a plain PNG folder) holds, read frame by frame:
// cameras, frames (damaged ones named), time span, ground truth, depth statistics.

#include <filesystem>

#include <nlohmann/json.hpp>

namespace tofnav::app {

/// Reads every frame of the recording at `dir`. Throws CommandError when it cannot be opened.
nlohmann::ordered_json inspect_recording(const std::filesystem::path& dir);

/// The same as text lines on stdout.
void print_recording_text(const nlohmann::ordered_json& summary);

}  // namespace tofnav::app
