// Soak: a small recording looped through Pipeline::process (the frame path `tofnav track` and
// `tofnav navigate` run: pelvic DRF, pointer, markerless impactor, reference-frame background)
// for --total frames, the time stamps and indices moved on by whole passes so the filters see
// time advance; each frame is scored against its truth as `tofnav track --report` does
// (eval::tally_frame), so that the report's stores are soaked too. Per block of --block frames
// it prints the resident memory (/proc/self/statm), the mean per-frame time (the pipeline's
// alone) and the values the tally holds; it exits 1 when the resident memory at the end
// exceeds --max-growth x its value after the first block.
//   bench_soak [--recording DIR | --preset P --scene S --sim-frames N] [--skip N]
//              [--total N] [--block N] [--max-growth X]
// Without --recording the frames are simulated in memory once (no colour: 224 x 172 pmd-224
// frames are ~0.2 MB each).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "drf/marker_geometry_io.hpp"
#include "eval/track_tally.hpp"
#include "io/mesh_io.hpp"
#include "pipeline/pipeline.hpp"
#include "pose/model.hpp"
#include "sensor/recording.hpp"
#include "sim/embedded_data.hpp"
#include "sim/impactor.hpp"
#include "sim/simulator.hpp"

namespace {

using namespace tofnav;

struct Options {
  std::string recording;  ///< empty: simulate
  std::string preset = "pmd-224", scene = "thr";
  int sim_frames = 560;      ///< frames simulated (thr: the whole workflow)
  int skip = 0;              ///< frames left out at the start of the loop
  long total = 100000;       ///< frames through the pipeline
  long block = 10000;        ///< frames per printed line
  double max_growth = 1.05;  ///< RSS at the end / RSS after the first block
};

struct Frames {
  sensor::SourceInfo info;
  std::vector<sensor::Frame> frames;
};

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "bench_soak: %s\n", message.c_str());
  std::exit(2);
}

std::unique_ptr<sensor::FrameSource> open(const Options& o) {
  if (!o.recording.empty()) {
    auto source = sensor::open_source(o.recording);
    if (!source) die(source.error());
    return std::move(*source);
  }
  sim::SceneRequest request;
  request.scene = o.scene;
  request.preset = o.preset;
  request.frames = o.sim_frames;
  request.color = false;
  auto source = sim::make_scene_source(request);
  if (!source) die(source.error());
  return std::move(*source);
}

Frames load(const Options& o) {
  Frames f;
  const std::unique_ptr<sensor::FrameSource> source = open(o);
  f.info = source->info();
  for (int k = 0; k < o.skip && source->next(); ++k) {
  }
  while (auto next = source->next()) {
    if (*next) f.frames.push_back(std::move(**next));
  }
  if (f.frames.empty()) die("no frames to loop");
  return f;
}

drf::MarkerGeometry tool(const std::string& name) {
  const auto text = sim::embedded_data("markers/" + name + ".json");
  auto g = drf::parse_marker_geometry_json(text.value_or(""), name);
  if (!g) die(g.error());
  return *g;
}

pipeline::Pipeline make_pipeline(const sensor::SourceInfo& info) {
  pipeline::PipelineConfig config;
  config.tools = {tool("pelvic-drf"), tool("femoral-drf"), tool("pointer")};
  config.reference = "pelvic-drf";
  geometry::Mesh mesh = sim::impactor_mesh();
  if (auto it = info.models.find("impactor"); it != info.models.end()) {
    if (auto m = io::read_mesh(it->second)) mesh = std::move(*m);
  }
  auto model = pose::build_model(mesh);
  if (!model) die(model.error());
  config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  auto pipe = pipeline::Pipeline::create(info, std::move(config));
  if (!pipe) die(pipe.error());
  return std::move(*pipe);
}

/// Resident set size in MiB (/proc/self/statm's second field, in pages).
double rss_mib() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0;
}

/// Values the tally holds: the impactor's evaluation, the tools' errors, the frame scores.
std::size_t held(const eval::TrackTally& t) {
  std::size_t n = t.evaluation.held() + t.scores.size();
  for (const auto& [name, e] : t.tool_errors) n += e.rotation_deg.held() + e.translation_mm.held();
  return n;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--recording" && has_value)
      o.recording = argv[++i];
    else if (a == "--preset" && has_value)
      o.preset = argv[++i];
    else if (a == "--scene" && has_value)
      o.scene = argv[++i];
    else if (a == "--sim-frames" && has_value)
      o.sim_frames = std::atoi(argv[++i]);
    else if (a == "--skip" && has_value)
      o.skip = std::atoi(argv[++i]);
    else if (a == "--total" && has_value)
      o.total = std::atol(argv[++i]);
    else if (a == "--block" && has_value)
      o.block = std::atol(argv[++i]);
    else if (a == "--max-growth" && has_value)
      o.max_growth = std::atof(argv[++i]);
    else {
      std::printf(
          "bench_soak [--recording DIR | --preset P --scene S --sim-frames N] [--skip N] "
          "[--total N] [--block N] [--max-growth X]\n");
      std::exit(a == "--help" ? 0 : 2);
    }
  }
  if (o.total < 1 || o.block < 1 || o.sim_frames < 1 || o.skip < 0 || !(o.max_growth > 0))
    die("--total, --block, --sim-frames must be positive, --skip not negative");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  const Frames f = load(o);
  pipeline::Pipeline pipe = make_pipeline(f.info);
  const auto n = static_cast<long>(f.frames.size());
  const double span = f.frames.back().t_ms - f.frames.front().t_ms + 1000.0 / 30.0;
  std::printf(
      "frames looped %ld (%s), rss before %.1f MiB\n", n,
      o.recording.empty() ? (o.scene + " " + o.preset + " simulated").c_str() : o.recording.c_str(),
      rss_mib());
  std::printf("%10s %10s %12s %10s %10s\n", "frames", "rss_mib", "mean_ms", "tracking", "held");
  std::fflush(stdout);
  double first_rss = 0, block_ms = 0;
  long tracking = 0;
  eval::TrackTally tally;  // as `tofnav track --report` keeps it
  for (long k = 0; k < o.total; ++k) {
    sensor::Frame frame = f.frames[static_cast<std::size_t>(k % n)];
    frame.t_ms += static_cast<double>(k / n) * span;
    frame.index += static_cast<int>((k / n) * n);
    const auto t0 = std::chrono::steady_clock::now();
    const pipeline::FrameResult r = pipe.process(frame);
    block_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    tracking += r.has_instrument && r.instrument.status == TrackStatus::tracking;
    ++tally.frames;
    eval::tally_frame(pipe.config().reference, frame, r, tally);
    if ((k + 1) % o.block != 0 && k + 1 != o.total) continue;
    const long in_block = (k % o.block) + 1;
    const double rss = rss_mib();
    if (first_rss == 0) first_rss = rss;
    std::printf("%10ld %10.1f %12.2f %10ld %10zu\n", k + 1, rss, block_ms / double(in_block),
                tracking, held(tally));
    std::fflush(stdout);
    block_ms = 0;
    tracking = 0;
  }
  const double growth = rss_mib() / first_rss;
  std::printf("rss growth after the first block: %.4f (limit %.2f)\n", growth, o.max_growth);
  return growth > o.max_growth ? 1 : 0;
}
