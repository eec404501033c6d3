// The live frame path on a recording's frames (default the demo's thr recording, made by
// `make demo`): back-projection, the marker tools, and the whole Pipeline::process in serve's
// worker mode (detection on its worker, the frame path tracks only). One iteration = one frame,
// the frames in order, cycled.
//   bench_pipeline [--recording DIR] [--skip N] [--frames N] [benchmark flags]
// (--skip: frames left out at the start, e.g. 300 for thr's navigation phase)

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "camera/cloud.hpp"
#include "drf/marker_geometry_io.hpp"
#include "drf/tracker.hpp"
#include "io/mesh_io.hpp"
#include "pipeline/pipeline.hpp"
#include "pose/model.hpp"
#include "sensor/recording.hpp"
#include "sim/embedded_data.hpp"
#include "sim/impactor.hpp"

namespace {

using namespace tofnav;

std::string g_recording = TOFNAV_SOURCE_DIR "/out/demo/thr-azure-nfov";
int g_frames = 120;
int g_skip = 0;

struct Frames {
  sensor::SourceInfo info;
  std::vector<sensor::Frame> frames;
  std::vector<camera::OrganizedCloud> clouds;  ///< each frame's, back-projected once
};

const Frames& frames() {
  static const Frames loaded = [] {
    Frames f;
    auto source = sensor::open_source(g_recording);
    if (!source) {
      std::fprintf(stderr, "bench_pipeline: %s\n", source.error().c_str());
      std::exit(1);
    }
    f.info = (*source)->info();
    for (int k = 0; k < g_skip && (*source)->next(); ++k) {
    }
    while (static_cast<int>(f.frames.size()) < g_frames) {
      auto next = (*source)->next();
      if (!next) break;
      if (*next) f.frames.push_back(std::move(**next));
    }
    const camera::RayTable rays(f.info.rig.depth);
    for (const auto& frame : f.frames)
      f.clouds.push_back(camera::backproject(frame.depth, rays, f.info.rig.depth_unit_mm));
    return f;
  }();
  return loaded;
}

drf::MarkerGeometry tool(const std::string& name) {
  const auto text = sim::embedded_data("markers/" + name + ".json");
  auto g = drf::parse_marker_geometry_json(text.value_or(""), name);
  if (!g) {
    std::fprintf(stderr, "bench_pipeline: %s\n", g.error().c_str());
    std::exit(1);
  }
  return *g;
}

// Frame k of the cycle, its time moved on by whole passes (the filters see time advance).
sensor::Frame frame_at(long k) {
  const Frames& f = frames();
  const auto n = static_cast<long>(f.frames.size());
  sensor::Frame frame = f.frames[static_cast<std::size_t>(k % n)];
  const double span = f.frames.back().t_ms - f.frames.front().t_ms + 33.3;
  frame.t_ms += static_cast<double>(k / n) * span;
  frame.index += static_cast<int>(k / n) * static_cast<int>(n);
  return frame;
}

double frame_at_time(long k) {
  const Frames& f = frames();
  const auto n = static_cast<long>(f.frames.size());
  const double span = f.frames.back().t_ms - f.frames.front().t_ms + 33.3;
  return f.frames[static_cast<std::size_t>(k % n)].t_ms + static_cast<double>(k / n) * span;
}

void BM_Backproject(benchmark::State& state) {
  const Frames& f = frames();
  const camera::RayTable rays(f.info.rig.depth);
  long k = 0;
  for (auto _ : state) {
    const sensor::Frame& frame = f.frames[static_cast<std::size_t>(k++ % f.frames.size())];
    auto cloud = camera::backproject(frame.depth, rays, f.info.rig.depth_unit_mm);
    benchmark::DoNotOptimize(cloud.points.data());
  }
}
BENCHMARK(BM_Backproject)->Unit(benchmark::kMillisecond);

void BM_MarkerTools(benchmark::State& state) {
  const Frames& f = frames();
  drf::DrfTracker tracker({tool("pelvic-drf"), tool("pointer")}, "pelvic-drf", f.info.rig.depth,
                          {});
  long k = 0;
  for (auto _ : state) {
    const std::size_t i = static_cast<std::size_t>(k % static_cast<long>(f.frames.size()));
    const double t_ms = frame_at_time(k++);
    auto r = tracker.process(f.frames[i].amplitude, f.clouds[i], t_ms);
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_MarkerTools)->Unit(benchmark::kMillisecond);

void BM_PipelineWorkerMode(benchmark::State& state) {
  const Frames& f = frames();
  pipeline::PipelineConfig config;
  config.tools = {tool("pelvic-drf"), tool("pointer")};
  config.reference = "pelvic-drf";
  config.detect_on_worker = true;
  geometry::Mesh mesh = sim::impactor_mesh();
  if (auto it = f.info.models.find("impactor"); it != f.info.models.end()) {
    if (auto m = io::read_mesh(it->second)) mesh = std::move(*m);
  }
  auto model = pose::build_model(mesh);
  if (!model) {
    state.SkipWithError(model.error().c_str());
    return;
  }
  config.instrument = std::make_shared<const pose::Model>(std::move(*model));
  auto pipe = pipeline::Pipeline::create(f.info, std::move(config));
  if (!pipe) {
    state.SkipWithError(pipe.error().c_str());
    return;
  }
  long k = 0;
  double drf = 0, pose = 0, background = 0;
  for (auto _ : state) {
    const pipeline::FrameResult r = pipe->process(frame_at(k++));
    drf += r.times.drf_ms, pose += r.times.pose_ms, background += r.times.background_ms;
  }
  state.counters["drf_ms"] = benchmark::Counter(drf, benchmark::Counter::kAvgIterations);
  state.counters["pose_ms"] = benchmark::Counter(pose, benchmark::Counter::kAvgIterations);
  state.counters["background_ms"] =
      benchmark::Counter(background, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PipelineWorkerMode)->Unit(benchmark::kMillisecond)->Iterations(360);

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--recording") == 0 && i + 1 < argc) {
      g_recording = argv[++i];
    } else if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      g_frames = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--skip") == 0 && i + 1 < argc) {
      g_skip = std::max(0, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("bench_pipeline [--recording DIR] [--skip N] [--frames N] [benchmark flags]\n");
      return 0;
    } else {
      rest.push_back(argv[i]);
    }
  }
  int count = static_cast<int>(rest.size());
  benchmark::Initialize(&count, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
