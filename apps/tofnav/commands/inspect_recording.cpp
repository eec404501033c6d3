#include "commands/inspect_recording.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "command.hpp"
#include "progress.hpp"
#include "sensor/recording.hpp"

namespace tofnav::app {
namespace {

using nlohmann::ordered_json;

ordered_json camera_json(const camera::PinholeCamera& c) {
  if (c.width <= 0) return nullptr;
  return {{"width", c.width}, {"height", c.height}, {"fx", c.fx},
          {"fy", c.fy},       {"cx", c.cx},         {"cy", c.cy}};
}

/// Depth over every valid pixel of every frame: a histogram of raw values (16 bits).
struct DepthTally {
  std::vector<std::uint64_t> histogram = std::vector<std::uint64_t>(65536, 0);
  std::uint64_t valid = 0, pixels = 0;
  double min_valid_share = 1.0;

  void add(const DepthImage& d) {
    std::uint64_t v = 0;
    for (const std::uint16_t p : d.pixels) {
      ++histogram[p];
      v += p != 0;
    }
    histogram[0] = 0;  // 0 = no measurement
    valid += v;
    pixels += d.pixels.size();
    if (!d.pixels.empty())
      min_valid_share = std::min(min_valid_share, double(v) / double(d.pixels.size()));
  }
  /// The raw value below which `q` of the valid pixels lie.
  int quantile(double q) const {
    const auto target = static_cast<std::uint64_t>(q * double(valid));
    std::uint64_t seen = 0;
    for (int k = 1; k < 65536; ++k) {
      seen += histogram[static_cast<std::size_t>(k)];
      if (seen > target) return k;
    }
    return 0;
  }
  ordered_json json(double unit_mm) const {
    if (valid == 0) return {{"valid_share", 0.0}};
    return {{"valid_share", double(valid) / double(pixels)},
            {"min_frame_valid_share", min_valid_share},
            {"min_mm", quantile(0.0) * unit_mm},
            {"p05_mm", quantile(0.05) * unit_mm},
            {"median_mm", quantile(0.5) * unit_mm},
            {"p95_mm", quantile(0.95) * unit_mm},
            {"max_mm", quantile(1.0 - 1e-12) * unit_mm}};
  }
};

/// What reading every frame found.
struct FrameTally {
  int read = 0, with_truth = 0, with_amplitude = 0, with_color = 0;
  std::vector<ordered_json> damaged;
  std::set<std::string> truth_objects;
  double first_ms = 0, last_ms = 0;
  DepthTally depth;
};

FrameTally read_frames(sensor::RecordingSource& source) {
  FrameTally t;
  Progress progress("inspect", source.frame_count());
  int position = 0;
  while (auto next = source.next()) {
    progress.update(++position);
    if (!next->ok()) {
      t.damaged.push_back({{"position", position - 1}, {"problem", next->error()}});
      continue;
    }
    const sensor::Frame& f = next->value();
    if (t.read == 0) t.first_ms = f.t_ms;
    t.last_ms = f.t_ms;
    ++t.read;
    t.with_amplitude += !f.amplitude.empty();
    t.with_color += !f.color.empty();
    if (f.truth) {
      ++t.with_truth;
      for (const auto& [name, object] : f.truth->objects) t.truth_objects.insert(name);
    }
    t.depth.add(f.depth);
  }
  return t;
}

}  // namespace

ordered_json inspect_recording(const std::filesystem::path& dir) {
  auto opened = sensor::open_folder_source(dir);
  if (!opened) throw CommandError{opened.error()};
  sensor::RecordingSource& source = **opened;
  const sensor::SourceInfo& info = source.info();
  const FrameTally t = read_frames(source);
  ordered_json models = ordered_json::object();
  for (const auto& [name, path] : info.models) models[name] = path.string();
  ordered_json j = {
      {"recording", dir.string()},
      {"description", info.description},
      {"generator", source.generator()},
      {"cameras",
       {{"depth", camera_json(info.rig.depth)},
        {"color", camera_json(info.rig.color)},
        {"depth_unit_mm", info.rig.depth_unit_mm}}},
      {"frames",
       {{"listed", source.frame_count()},
        {"read", t.read},
        {"damaged", t.damaged.size()},
        {"with_amplitude", t.with_amplitude},
        {"with_color", t.with_color}}},
      {"time_span_ms",
       {{"first", t.first_ms}, {"last", t.last_ms}, {"span", t.last_ms - t.first_ms}}},
      {"ground_truth",
       {{"present", t.with_truth > 0}, {"frames", t.with_truth}, {"objects", t.truth_objects}}},
      {"depth", t.depth.json(info.rig.depth_unit_mm)},
      {"models", models},
      {"damaged_frames", t.damaged},
      {"problems", source.problems()}};
  if (t.read > 1) j["time_span_ms"]["mean_period"] = (t.last_ms - t.first_ms) / (t.read - 1);
  return j;
}

void print_recording_text(const ordered_json& s) {
  const auto& d = s["cameras"]["depth"];
  std::printf("%s: recording (%s)\n", s["recording"].get<std::string>().c_str(),
              s["description"].get<std::string>().c_str());
  std::printf("  depth camera %dx%d, fx %.2f fy %.2f cx %.2f cy %.2f px, unit %g mm\n",
              d["width"].get<int>(), d["height"].get<int>(), d["fx"].get<double>(),
              d["fy"].get<double>(), d["cx"].get<double>(), d["cy"].get<double>(),
              s["cameras"]["depth_unit_mm"].get<double>());
  if (const auto& c = s["cameras"]["color"]; !c.is_null()) {
    std::printf("  colour camera %dx%d, fx %.2f fy %.2f px\n", c["width"].get<int>(),
                c["height"].get<int>(), c["fx"].get<double>(), c["fy"].get<double>());
  } else {
    std::printf("  no colour camera\n");
  }
  const auto& f = s["frames"];
  const auto& t = s["time_span_ms"];
  std::printf(
      "  frames: %d listed, %d read, %d damaged (amplitude in %d, colour in %d); %.1f s "
      "(%.1f to %.1f ms)\n",
      f["listed"].get<int>(), f["read"].get<int>(), f["damaged"].get<int>(),
      f["with_amplitude"].get<int>(), f["with_color"].get<int>(), t["span"].get<double>() / 1000,
      t["first"].get<double>(), t["last"].get<double>());
  for (const auto& damaged : s["damaged_frames"])
    std::printf("    damaged: %s\n", damaged["problem"].get<std::string>().c_str());
  const auto& g = s["ground_truth"];
  std::string objects;
  for (const auto& o : g["objects"]) objects += " " + o.get<std::string>();
  std::printf("  ground truth: %s (%d frames;%s)\n", g["present"].get<bool>() ? "yes" : "no",
              g["frames"].get<int>(), objects.empty() ? " no objects" : objects.c_str());
  const auto& z = s["depth"];
  if (z.contains("median_mm")) {
    std::printf(
        "  depth: %.1f %% valid (worst frame %.1f %%), %.0f / %.0f / %.0f / %.0f / %.0f mm "
        "(min / p5 / median / p95 / max)\n",
        100 * z["valid_share"].get<double>(), 100 * z["min_frame_valid_share"].get<double>(),
        z["min_mm"].get<double>(), z["p05_mm"].get<double>(), z["median_mm"].get<double>(),
        z["p95_mm"].get<double>(), z["max_mm"].get<double>());
  } else {
    std::printf("  depth: no valid pixel\n");
  }
}

}  // namespace tofnav::app
