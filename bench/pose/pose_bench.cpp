// Instrument pose stages on simulated lab frames (azure-nfov, 640 x 576, 700 mm, noise on):
// normals over the whole cloud, model building, ICP from a perturbed truth, detection from
// scratch (the tracker reset before every frame) and a whole tracked frame; and a tracked
// pmd-224 frame at 1000 mm with and without the temporal averaging.

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <memory>
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "camera/cloud.hpp"
#include "pose/tracker.hpp"
#include "sim/impactor.hpp"
#include "sim/simulator.hpp"

namespace {

using namespace tofnav;

struct BenchFrame {
  camera::OrganizedCloud cloud;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  double t_ms = 0;
};

struct Data {
  camera::PinholeCamera camera;
  std::vector<BenchFrame> frames;  ///< frames 0, 1 of each 10-frame orientation block
  std::shared_ptr<const pose::Model> model;
};

/// Frames `indices` of a simulated `request` (no colour), and the impactor model; with
/// `without_impactor` the same scene with the impactor taken out (nothing to find).
Data load(sim::SceneRequest request, std::initializer_list<int> indices,
          bool without_impactor = false) {
  Data out;
  request.color = false;
  auto scene = sim::build_scene(request);
  if (!scene.ok()) throw std::runtime_error(scene.error());
  if (without_impactor) {
    auto& objects = scene->objects;
    std::erase_if(objects, [](const sim::SceneObject& o) {
      return o.name == "impactor" || o.parent == "impactor";  // with what it holds
    });
  }
  auto source =
      sim::make_simulated_source(std::move(*scene), request.preset, sim::render_options(request));
  if (!source.ok()) throw std::runtime_error(source.error());
  const sensor::SourceInfo& info = (*source)->info();
  out.camera = info.rig.depth;
  const camera::RayTable rays(info.rig.depth);
  for (int index : indices) {
    const sim::RenderedFrame r = (*source)->render(index);
    BenchFrame f;
    f.cloud = camera::backproject(r.tof.depth_mm, rays);
    if (!without_impactor) f.truth = r.truth.objects.at("impactor").to_camera;
    f.t_ms = (*source)->scene().t_ms(index);
    out.frames.push_back(std::move(f));
  }
  auto model = pose::build_model(sim::impactor_mesh());
  if (!model.ok()) throw std::runtime_error(model.error());
  out.model = std::make_shared<const pose::Model>(std::move(model.value()));
  return out;
}

const Data& data() {
  static const Data d = [] {
    sim::SceneRequest request;  // lab, azure-nfov, 700 mm
    request.frames = 42;
    return load(request, {0, 1, 10, 11, 20, 21, 30, 31, 40, 41});
  }();
  return d;
}

void BM_Normals(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    auto n = pose::estimate_normals(d.frames[0].cloud, d.camera.fx);
    benchmark::DoNotOptimize(n.data());
  }
}
BENCHMARK(BM_Normals)->Unit(benchmark::kMillisecond);

void BM_BuildModel(benchmark::State& state) {
  const geometry::Mesh mesh = sim::impactor_mesh();
  for (auto _ : state) {
    auto m = pose::build_model(mesh);
    benchmark::DoNotOptimize(&m);
  }
}
BENCHMARK(BM_BuildModel)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Icp(benchmark::State& state) {
  const Data& d = data();
  const BenchFrame& f = d.frames[0];
  Eigen::Isometry3d start = f.truth;
  start.pretranslate(Eigen::Vector3d(3, -2, 4));
  start.rotate(Eigen::AngleAxisd(0.04, Eigen::Vector3d::UnitX()));
  for (auto _ : state) {
    auto r = pose::refine_icp(*d.model, start, f.cloud, d.camera);
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_Icp)->Unit(benchmark::kMillisecond);

/// The median of `ms` (one entry per iteration).
double median(std::vector<double> ms) {
  if (ms.empty()) return 0;
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

/// Detection from scratch: the tracker is reset before each frame (`count` frames of `d`, the
/// even ones, in turn); with `after_vain_search`, the odd frame before it is processed first
/// (not timed): the detection timed follows a full search that found nothing (a frame without
/// the instrument after the first). `found_share` counts verified poses; `median_ms` the
/// median frame.
void detect_from_scratch(benchmark::State& state, const Data& d, std::size_t count,
                         bool after_vain_search = false) {
  pose::InstrumentTracker tracker(d.model);
  std::size_t k = 0, found = 0, runs = 0;
  std::vector<double> ms;
  for (auto _ : state) {
    const std::size_t i = 2 * (k++ % count);
    state.PauseTiming();
    tracker.reset();
    if (after_vain_search) tracker.process(d.frames[i + 1].cloud, d.camera, d.frames[i + 1].t_ms);
    state.ResumeTiming();
    const BenchFrame& f = d.frames[i];
    const auto t0 = std::chrono::steady_clock::now();
    const pose::PoseResult r = tracker.process(f.cloud, d.camera, f.t_ms + 1000);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    found += r.status == TrackStatus::tracking;
    ++runs;
  }
  state.counters["found_share"] = runs > 0 ? double(found) / double(runs) : 0.0;
  state.counters["median_ms"] = median(std::move(ms));
}

void BM_DetectFromScratch(benchmark::State& state) {
  detect_from_scratch(state, data(), 5);
}
BENCHMARK(BM_DetectFromScratch)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

/// Detection from scratch at 400 mm (the instrument large in the view, partly cut off by the
/// image border in some orientations): frames 0, 20, ... 180.
void BM_DetectFromScratch400(benchmark::State& state) {
  static const Data d = [] {
    sim::SceneRequest request;
    request.frames = 200;
    request.distance_mm = 400;
    return load(request, {0,   1,   20,  21,  40,  41,  60,  61,  80,  81,
                          100, 101, 120, 121, 140, 141, 160, 161, 180, 181});
  }();
  detect_from_scratch(state, d, 10);
}
BENCHMARK(BM_DetectFromScratch400)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

/// The same lab frames (azure-nfov, 700 mm) with the impactor taken out: how soon a detection
/// gives up on a frame with nothing to find (after a first full search found nothing).
void BM_DetectNothingAzure(benchmark::State& state) {
  static const Data d = [] {
    sim::SceneRequest request;
    request.frames = 42;
    return load(request, {0, 1, 10, 11, 20, 21, 30, 31, 40, 41}, true);
  }();
  detect_from_scratch(state, d, 5, true);
}
BENCHMARK(BM_DetectNothingAzure)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

/// A tracked frame: the tracker holds the pose of frame 0 and processes frame 1. Counts the
/// frames tracked without re-detection, and of those the ones the end-over-end check ran on.
void tracked_frame(benchmark::State& state, const pose::TrackerParams& params) {
  const Data& d = data();
  pose::InstrumentTracker tracker(d.model, params);
  const BenchFrame& a = d.frames[0];
  const BenchFrame& b = d.frames[1];
  std::size_t tracked = 0, checked = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    tracker.reset();
    tracker.process(a.cloud, d.camera, a.t_ms);
    state.ResumeTiming();
    const pose::PoseResult r = tracker.process(b.cloud, d.camera, b.t_ms);
    const bool held = r.status == TrackStatus::tracking && !r.redetected;
    tracked += held;
    checked += held && r.flip_ratio.has_value();
    ++runs;
  }
  state.counters["tracked_share"] = runs > 0 ? double(tracked) / double(runs) : 0.0;
  state.counters["checked_share"] = runs > 0 ? double(checked) / double(runs) : 0.0;
}

void BM_TrackedFrame(benchmark::State& state) {
  tracked_frame(state, {});
}
BENCHMARK(BM_TrackedFrame)->Unit(benchmark::kMillisecond);

/// The same frame with the end-over-end check (every 5th tracked frame runs it: four turns
/// refined by ICP, rendered and compared by pixels).
void BM_TrackedFrameWithFlipCheck(benchmark::State& state) {
  pose::TrackerParams params;
  params.flip.check_every = 1;
  tracked_frame(state, params);
}
BENCHMARK(BM_TrackedFrameWithFlipCheck)->Unit(benchmark::kMillisecond);

/// pmd-224 lab frames at 1000 mm (224 x 172, 10-20 mm of noise: smoothed, averaged over
/// time): the first six frames of one still orientation.
const Data& pmd224_data() {
  static const Data d = [] {
    sim::SceneRequest request;
    request.preset = "pmd-224";
    request.distance_mm = 1000;
    request.frames = 6;
    return load(request, {0, 1, 2, 3, 4, 5});
  }();
  return d;
}

/// Detection from scratch on pmd-224 lab frames at 1000 mm (frames 0, 2, 4: one orientation;
/// a single noisy frame, no averaging window yet).
void BM_DetectFromScratchPmd224(benchmark::State& state) {
  detect_from_scratch(state, pmd224_data(), 3);
}
BENCHMARK(BM_DetectFromScratchPmd224)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

/// The same pmd-224 frames with the impactor taken out.
void BM_DetectNothingPmd224(benchmark::State& state) {
  static const Data d = [] {
    sim::SceneRequest request;
    request.preset = "pmd-224";
    request.distance_mm = 1000;
    request.frames = 6;
    return load(request, {0, 1, 2, 3, 4, 5}, true);
  }();
  detect_from_scratch(state, d, 3, true);
}
BENCHMARK(BM_DetectNothingPmd224)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

/// A tracked pmd-224 frame: the tracker has seen frames 0-4 (held from the true pose, so the
/// averaging window is full) and processes frame 5 from its own prediction. With
/// TrackerParams::temporal.frames 1 (no averaging, no lighter smoothing) the same frame is
/// compared: `tracked_share` says whether it was held (measured: with averaging 1, 10.8 ms;
/// without 0, the pose failed verification and the frame went to re-detection: 602 ms with
/// the 4 detection rounds of a smoothed frame, 272 ms with 2).
void tracked_pmd224_frame(benchmark::State& state, int temporal_frames) {
  const Data& d = pmd224_data();
  pose::TrackerParams params;
  params.noisy.temporal.frames = temporal_frames;
  pose::InstrumentTracker tracker(d.model, params);
  pose::FrameHints hold;
  hold.allow_detection = false;
  std::size_t tracked = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    tracker.reset();
    for (std::size_t k = 0; k < 5; ++k) {
      hold.predicted_model_to_camera = d.frames[k].truth;
      tracker.process(d.frames[k].cloud, d.camera, d.frames[k].t_ms, hold);
    }
    state.ResumeTiming();
    const pose::PoseResult r = tracker.process(d.frames[5].cloud, d.camera, d.frames[5].t_ms);
    tracked += r.status == TrackStatus::tracking && !r.redetected;
    ++runs;
  }
  state.counters["tracked_share"] = runs > 0 ? double(tracked) / double(runs) : 0.0;
}

void BM_TrackedFramePmd224(benchmark::State& state) {
  tracked_pmd224_frame(state, pose::TemporalParams{}.frames);
}
BENCHMARK(BM_TrackedFramePmd224)->Unit(benchmark::kMillisecond);

void BM_TrackedFramePmd224NoAveraging(benchmark::State& state) {
  tracked_pmd224_frame(state, 1);
}
BENCHMARK(BM_TrackedFramePmd224NoAveraging)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
