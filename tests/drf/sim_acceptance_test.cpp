// Acceptance of the DRF tracker on the simulator's hand-held and THR scenes (issue 5):
// azure-nfov at 500-1000 mm: rotation RMS <= 0.3 deg, translation RMS <= 1 mm, correct
// identification in >= 99.5 % of frames with three or more markers visible, no wrong
// correspondence accepted (also with spurious bright blobs painted into the amplitude image);
// pmd-224 at 500-800 mm: rotation RMS <= 0.8 deg, translation RMS <= 2 mm.
// Built only when the simulator module exists.

#include <algorithm>
#include <cstdio>
#include <random>
#include <tuple>
#include <utility>

#include <gtest/gtest.h>

#include "camera/cloud.hpp"
#include "drf/pose_error.hpp"
#include "drf/tracker.hpp"
#include "sim/simulator.hpp"
#include "sim/tof_model.hpp"
#include "test_util.hpp"

namespace tofnav::drf {
namespace {

struct Figures {
  int frames = 0, frames_3plus = 0, identified = 0, wrong = 0, tracking = 0;
  std::vector<double> rot, trans, rot_raw, trans_raw;
};

// Markers whose centre pixel shows the DRF itself (not a hand or another object in front).
int visible_markers(const MarkerGeometry& g, const sensor::Frame& frame,
                    const sensor::SourceInfo& info, const std::string& object) {
  if (!frame.truth || frame.truth->mask.empty()) return static_cast<int>(g.markers.size());
  int id = -1;
  for (const auto& [value, name] : info.mask_ids)
    if (name == object) id = value;
  const auto it = frame.truth->objects.find(object);
  if (id < 0 || it == frame.truth->objects.end()) return 0;
  int n = 0;
  for (const auto& m : g.markers) {
    const Eigen::Vector3d c = it->second.to_camera * m;
    if (c.z() <= 0) continue;
    const Eigen::Vector2d px = info.rig.depth.project(c);
    const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
    if (!frame.truth->mask.contains(x, y)) continue;
    n += frame.truth->mask(x, y) == id;
  }
  return n;
}

// Frame `index` of a simulated source as the recording would hold it (depth in the preset's
// unit, amplitude clamped to 16 bits), rendered directly: a window of a long workflow costs
// only its own frames.
sensor::Frame render_frame(sim::SimulatedSource& source, int index) {
  sim::RenderedFrame r = source.render(index);
  sensor::Frame f;
  f.index = index;
  f.t_ms = source.scene().t_ms(index);
  const double unit = source.info().rig.depth_unit_mm;
  f.depth = DepthImage(r.tof.depth_mm.width, r.tof.depth_mm.height, 0);
  for (std::size_t i = 0; i < r.tof.depth_mm.pixels.size(); ++i) {
    const float z = r.tof.depth_mm.pixels[i];
    if (z > 0)
      f.depth.pixels[i] =
          static_cast<std::uint16_t>(std::clamp(std::round(z / unit), 0.0, 65535.0));
  }
  f.amplitude = Image16(r.tof.amplitude.width, r.tof.amplitude.height, 0);
  for (std::size_t i = 0; i < r.tof.amplitude.pixels.size(); ++i)
    f.amplitude.pixels[i] = static_cast<std::uint16_t>(
        std::clamp(std::round(static_cast<double>(r.tof.amplitude.pixels[i])), 0.0, 65535.0));
  f.truth = std::move(r.truth);
  return f;
}

// Frames [first, first + frames) of the scene (the scene itself as long as its default, or
// first + frames when that is longer).
Figures run(const std::string& scene, const std::string& preset, double distance, int frames,
            bool spurious, std::uint64_t seed, int first = 0) {
  Figures fig;
  sim::SceneRequest request;
  request.scene = scene;
  request.preset = preset;
  request.distance_mm = distance;
  request.frames = first > 0 ? std::max(560, first + frames) : frames;
  request.seed = seed;
  request.color = false;  // the tracker runs on the ToF images alone here
  auto source = sim::make_simulated_source(request);
  EXPECT_TRUE(source.ok()) << source.error();
  if (!source.ok()) return fig;
  const sensor::SourceInfo& info = (*source)->info();
  const std::vector<MarkerGeometry> tools = {test::repo_geometry("pelvic-drf"),
                                             test::repo_geometry("femoral-drf"),
                                             test::repo_geometry("pointer")};
  const std::vector<std::string> truth_names = {"drf", "femoral_drf", "pointer"};
  TrackerParams params;
  // The depth calibration. The preset declares its systematic distance error (wiggling, offset,
  // trend); correcting it is the calibration module's job on a real sensor, and here the
  // preset's own model stands in for that calibration (an exact one: what remains is the
  // random noise, the quantisation and the mixed pixels).
  auto tof = sim::preset(preset);
  EXPECT_TRUE(tof.ok()) << tof.error();
  if (tof.ok()) {
    const sim::ToFModel model(*tof);
    params.distance_error = [model](double d) { return model.systematic_error_mm(d); };
  }
  DrfTracker tracker(tools, "pelvic-drf", info.rig.depth, params);
  const camera::RayTable rays(info.rig.depth);
  std::mt19937_64 rng(seed);
  for (int index = first; index < first + frames; ++index) {
    sensor::Frame frame = render_frame(**source, index);
    if (spurious) {  // up to 6 saturated discs of 1.5-5 px radius anywhere
      std::uniform_real_distribution<double> u(0.0, 1.0);
      const int n = static_cast<int>(rng() % 7);
      for (int k = 0; k < n; ++k) {
        const double cx = 10 + u(rng) * (frame.amplitude.width - 20),
                     cy = 10 + u(rng) * (frame.amplitude.height - 20);
        const double r = 1.5 + 3.5 * u(rng);
        for (int y = static_cast<int>(cy - r) - 1; y <= static_cast<int>(cy + r) + 1; ++y)
          for (int x = static_cast<int>(cx - r) - 1; x <= static_cast<int>(cx + r) + 1; ++x)
            if (frame.amplitude.contains(x, y) && std::hypot(x - cx, y - cy) <= r)
              frame.amplitude(x, y) = 65535;
      }
    }
    const auto cloud = camera::backproject(frame.depth, rays, info.rig.depth_unit_mm);
    const DrfFrameResult r = tracker.process(frame.amplitude, cloud, frame.t_ms);
    ++fig.frames;
    for (std::size_t k = 0; k < tools.size(); ++k) {
      if (!frame.truth) continue;
      const auto truth = frame.truth->objects.find(truth_names[k]);
      if (truth == frame.truth->objects.end()) continue;
      const ToolResult& tr = r.tools[k];
      const bool three = visible_markers(tools[k], frame, info, truth_names[k]) >= 3;
      fig.frames_3plus += three;
      if (tr.raw_to_camera) {
        const PoseError e = pose_error(*tr.raw_to_camera, truth->second.to_camera);
        if (e.translation_mm > 10.0) {
          ++fig.wrong;
        } else if (three) {
          ++fig.identified;
        }
      }
      if (k != 0) continue;
      if (tr.raw_to_camera) {
        const PoseError e = pose_error(*tr.raw_to_camera, truth->second.to_camera);
        fig.rot_raw.push_back(e.rotation_deg);
        fig.trans_raw.push_back(e.translation_mm);
      }
      if (tr.status == TrackStatus::tracking) {
        ++fig.tracking;
        const PoseError e = pose_error(tr.tool_to_camera, truth->second.to_camera);
        fig.rot.push_back(e.rotation_deg);
        fig.trans.push_back(e.translation_mm);
      }
    }
  }
  const auto r = summarize(fig.rot), t = summarize(fig.trans), rr = summarize(fig.rot_raw),
             tt = summarize(fig.trans_raw);
  std::cout << scene << " " << preset << " " << distance << " mm, frames " << first << "-"
            << first + frames - 1 << (spurious ? " +spurious" : "") << ": " << fig.frames
            << " frames; identified " << fig.identified << " / " << fig.frames_3plus
            << " tool-frames with >= 3 markers; wrong " << fig.wrong << "; DRF tracking in "
            << fig.tracking << " frames; filtered rotation deg mean " << r.mean << " sd " << r.sd
            << " rms " << r.rms << " p95 " << r.p95 << " max " << r.max << "; translation mm mean "
            << t.mean << " sd " << t.sd << " rms " << t.rms << " p95 " << t.p95 << " max " << t.max
            << "; raw rotation rms " << rr.rms << ", translation rms " << tt.rms << "\n";
  return fig;
}

// Rendering dominates the run time (~0.5 s of CPU per azure-nfov frame): few frames per run,
// fewer still under the sanitizers.
#ifdef TOFNAV_SANITIZED
constexpr int kFrameDivisor = 4;
#else
constexpr int kFrameDivisor = 1;
#endif
int frames(int n) {
  return std::max(12, n / kFrameDivisor);
}

// `pooled_identification`: the identification rate is asserted by the caller over a whole
// scene's windows (one window of 54 tool-frames cannot resolve 99.5 %: one miss is 1.9 %).
void expect_accuracy(const Figures& f, double rot_rms_deg, double trans_rms_mm,
                     bool pooled_identification = false) {
  EXPECT_EQ(f.wrong, 0);
  if (!pooled_identification) {
    EXPECT_GE(f.identified, 0.995 * f.frames_3plus);
  }
  EXPECT_LE(summarize(f.rot).rms, rot_rms_deg);
  EXPECT_LE(summarize(f.trans).rms, trans_rms_mm);
}

TEST(DrfSimAcceptance, HandheldAzure) {
  for (double d : {500.0, 750.0, 1000.0})
    expect_accuracy(run("handheld", "azure-nfov", d, frames(45), false, 31), 0.3, 1.0);
}

// The thr workflow in windows: the pointer brought in fast and tilted to the first two
// landmarks (frames 84-173: pointer:moving, landmark:asis_right, pointer:moving), and the
// navigation phase where the assistant's hand passes in front of the DRF and hides some of its
// spheres (frames 440-499), with spurious blobs. (The whole 560-frame workflow, measured once
// outside the suite: DRF identified in 553 / 554 frames with >= 3 markers visible, pointer in
// 339 / 339, none wrong.)
TEST(DrfSimAcceptance, ThrAzureWithSpuriousBlobs) {
  const Figures pointer = run("thr", "azure-nfov", 750.0, frames(90), false, 32, 84);
  const Figures occluded = run("thr", "azure-nfov", 750.0, frames(60), true, 33, 440);
  expect_accuracy(pointer, 0.3, 1.0, true);
  expect_accuracy(occluded, 0.3, 1.0, true);
  // The identification rate over the scene's two windows together.
  EXPECT_GE(pointer.identified + occluded.identified,
            0.995 * (pointer.frames_3plus + occluded.frames_3plus));
  expect_accuracy(run("handheld", "azure-nfov", 750.0, frames(45), true, 34), 0.3, 1.0);
}

TEST(DrfSimAcceptance, HandheldPmd224) {
  // Four seeds pooled per distance: at 800 mm single 120-frame runs spread 0.755-0.814 deg
  // around the limit (seeds 35-38), one run alone would pass or fail by the seed's luck.
  for (double d : {500.0, 800.0}) {
    Figures pooled;
    for (std::uint64_t seed = 35; seed <= 38; ++seed) {
      const Figures f = run("handheld", "pmd-224", d, frames(120), false, seed);
      pooled.frames += f.frames;
      pooled.frames_3plus += f.frames_3plus;
      pooled.identified += f.identified;
      pooled.wrong += f.wrong;
      pooled.tracking += f.tracking;
      for (auto [to, from] : {std::pair{&pooled.rot, &f.rot}, {&pooled.trans, &f.trans}})
        to->insert(to->end(), from->begin(), from->end());
    }
    std::printf(
        "handheld pmd-224 %.0f mm, seeds 35-38 pooled: %d frames, rotation rms %.3f deg, "
        "translation rms %.3f mm\n",
        d, pooled.frames, summarize(pooled.rot).rms, summarize(pooled.trans).rms);
    expect_accuracy(pooled, 0.8, 2.0);
  }
}

// The pointer through the thr workflow at pmd-224 (224 x 172 px, 5-10 mm depth noise; the
// preset's own distance model stands in for the calibration, as in run()): every sphere is a
// saturated blob of 2-3 px radius without rim depth, so the centres come from the ring around
// each blob (MarkerCenters.TrackerPlacesRingFallbackCentresAboveThePlate). Frames `count_from`
// to `last`, the tracker started at `first`; the pointer counted where the truth shows at least
// three of its spheres inside the image.
struct PointerFigures {
  int frames_3plus = 0, tracked = 0;
  std::vector<double> tip_error;  ///< tracked frames: filtered tip vs the true tip, camera, mm
  Eigen::Vector3d tip_error_sum = Eigen::Vector3d::Zero();
};

PointerFigures run_pointer(int first, int count_from, int last) {
  PointerFigures fig;
  sim::SceneRequest request;
  request.scene = "thr";
  request.preset = "pmd-224";
  request.frames = 560;
  request.seed = 39;
  request.color = false;
  auto source = sim::make_simulated_source(request);
  EXPECT_TRUE(source.ok()) << source.error();
  if (!source.ok()) return fig;
  const sensor::SourceInfo& info = (*source)->info();
  const std::vector<MarkerGeometry> tools = {test::repo_geometry("pelvic-drf"),
                                             test::repo_geometry("pointer")};
  TrackerParams params;
  const sim::ToFModel model(*sim::preset("pmd-224"));
  params.distance_error = [model](double d) { return model.systematic_error_mm(d); };
  DrfTracker tracker(tools, "pelvic-drf", info.rig.depth, params);
  const camera::RayTable rays(info.rig.depth);
  const Eigen::Vector3d tip = *tools[1].tip;
  for (int index = first; index <= last; ++index) {
    const sensor::Frame frame = render_frame(**source, index);
    const auto cloud = camera::backproject(frame.depth, rays, info.rig.depth_unit_mm);
    const DrfFrameResult r = tracker.process(frame.amplitude, cloud, frame.t_ms);
    if (index < count_from || !frame.truth) continue;
    const auto truth = frame.truth->objects.find("pointer");
    if (truth == frame.truth->objects.end()) continue;
    if (visible_markers(tools[1], frame, info, "pointer") < 3) continue;
    ++fig.frames_3plus;
    const ToolResult& p = r.tools[1];
    if (p.status != TrackStatus::tracking) continue;
    ++fig.tracked;
    const Eigen::Vector3d e = p.tool_to_camera * tip - truth->second.to_camera * tip;
    fig.tip_error.push_back(e.norm());
    fig.tip_error_sum += e;
  }
  const auto t = summarize(fig.tip_error);
  std::printf(
      "thr pmd-224 pointer, frames %d-%d: tracked in %d / %d frames with >= 3 spheres in view; "
      "tip error rms %.2f max %.2f mm, mean error vector %.2f mm\n",
      count_from, last, fig.tracked, fig.frames_3plus, t.rms, t.max,
      fig.tip_error.empty() ? 0.0 : fig.tip_error_sum.norm() / fig.tip_error.size());
  return fig;
}

// The pivot (frames 27-84; two spheres leave the top of the image for half a second of it, and
// three spheres without a prior are not acquired) and the hold on the left pubic tubercle
// (frames 303-348), where one sphere is cut by the image's top edge and the pointer is tracked
// on three, from the prior of its last four-sphere pose: the tracker runs from the hold on the
// right pubic tubercle (frame 237) as in the workflow. Measured: pivot 32 / 44 frames, tip RMS
// 1.68 mm, mean error 0.47 mm; left tubercle 45 / 46, 2.30 mm, 1.37 mm (with the centres on
// the plate instead of above it: 30 / 44 and 0 / 46).
TEST(DrfSimAcceptance, ThrPointerPmd224) {
#ifdef TOFNAV_SANITIZED
  GTEST_SKIP() << "176 rendered frames: measured in the normal build";
#endif
  for (const auto& [first, count_from, last, share] :
       {std::tuple{20, 27, 84, 0.65}, std::tuple{237, 303, 348, 0.9}}) {
    const PointerFigures f = run_pointer(first, count_from, last);
    EXPECT_GE(f.tracked, share * f.frames_3plus);
    EXPECT_LE(summarize(f.tip_error).rms, 3.0);
    ASSERT_FALSE(f.tip_error.empty());
    EXPECT_LE(f.tip_error_sum.norm() / static_cast<double>(f.tip_error.size()), 2.0);
  }
}

}  // namespace
}  // namespace tofnav::drf
