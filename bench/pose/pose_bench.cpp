// Instrument pose stages on simulated lab frames (azure-nfov, 640 x 576, 700 mm, noise on):
// normals over the whole cloud, model building, ICP from a perturbed truth, detection from
// scratch (the tracker reset before every frame) and a whole tracked frame; and a tracked
// pmd-224 frame at 1000 mm with and without the temporal averaging.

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

/// Frames `indices` of a simulated `request` (no colour), and the impactor model.
Data load(sim::SceneRequest request, std::initializer_list<int> indices) {
  Data out;
  request.color = false;
  auto source = sim::make_simulated_source(request);
  if (!source.ok()) throw std::runtime_error(source.error());
  const sensor::SourceInfo& info = (*source)->info();
  out.camera = info.rig.depth;
  const camera::RayTable rays(info.rig.depth);
  for (int index : indices) {
    const sim::RenderedFrame r = (*source)->render(index);
    BenchFrame f;
    f.cloud = camera::backproject(r.tof.depth_mm, rays);
    f.truth = r.truth.objects.at("impactor").to_camera;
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

/// Detection from scratch: the tracker is reset before each frame (5 orientations in turn).
void BM_DetectFromScratch(benchmark::State& state) {
  const Data& d = data();
  pose::InstrumentTracker tracker(d.model);
  std::size_t k = 0, found = 0, runs = 0;
  for (auto _ : state) {
    tracker.reset();
    const BenchFrame& f = d.frames[2 * (k++ % 5)];
    const pose::PoseResult r = tracker.process(f.cloud, d.camera, f.t_ms);
    found += r.status == TrackStatus::tracking;
    ++runs;
  }
  state.counters["found_share"] = runs > 0 ? double(found) / double(runs) : 0.0;
}
BENCHMARK(BM_DetectFromScratch)->Unit(benchmark::kMillisecond);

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
