#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "camera/cloud.hpp"
#include "drf/blob_detection.hpp"
#include "drf/marker_centers.hpp"
#include "drf/pose_error.hpp"
#include "drf/tracker.hpp"
#include "geometry/rotation.hpp"
#include "synthetic_scene.hpp"
#include "test_util.hpp"

namespace tofnav::drf {
namespace {

// Azure-Kinect-NFOV-like depth camera (DESIGN.md: 640 x 576, 75 x 65 deg).
camera::PinholeCamera azure() {
  return camera::PinholeCamera::from_fov(640, 576, 75.0, 65.0);
}

TEST(BlobDetection, SubPixelCentresOfSaturatedDiscs) {
  std::mt19937_64 rng(21);
  const auto cam = azure();
  std::vector<test::SpuriousDisc> discs;
  std::uniform_real_distribution<double> ux(40, 600), uy(40, 536), ur(1.5, 6.0);
  for (int k = 0; k < 12; ++k) discs.push_back({{ux(rng), uy(rng)}, ur(rng), 1.0});
  const auto img = test::render(cam, {}, discs, rng);
  const BlobDetection det = detect_blobs(img.amplitude);
  ASSERT_EQ(det.blobs.size(), discs.size());
  double worst = 0.0;
  for (const auto& d : discs) {
    double best = 1e9;
    for (const auto& b : det.blobs) best = std::min(best, (b.center - d.center).norm());
    worst = std::max(worst, best);
  }
  std::cout << "worst blob centre error " << worst << " px over 12 discs of 1.5-6 px radius\n";
  EXPECT_LT(worst, 0.1);
  // A streak is not a sphere.
  const auto streak = test::render(cam, {}, {{{300, 300}, 3.0, 4.0}}, rng);
  EXPECT_TRUE(detect_blobs(streak.amplitude).blobs.empty());
}

TEST(MarkerCenters, SphereCentresFromTheRimDepth) {
  std::mt19937_64 rng(22);
  const auto cam = azure();
  const MarkerGeometry pelvic = test::repo_geometry("pelvic-drf");
  for (double z : {500.0, 750.0, 1000.0}) {
    test::SceneTool tool{&pelvic, test::random_facing_pose(rng, z, z + 1, 40.0), {}};
    const auto img = test::render(cam, {tool}, {}, rng);
    const auto blobs = detect_blobs(img.amplitude);
    ASSERT_EQ(blobs.blobs.size(), 4u) << z;
    const auto cloud = camera::backproject(img.depth_mm, camera::RayTable(cam));
    CenterParams cp;
    cp.fallback_offset = tool.plate_offset;  // the plate 9 mm behind the centres (known mount)
    const auto centers = locate_markers(blobs.blobs, cloud, cam, pelvic.sphere_radius(), cp);
    double sq = 0.0;
    int rim = 0;
    for (const auto& c : centers) {
      ASSERT_TRUE(c.ok) << c.reason;
      double best = 1e9;
      for (const auto& m : pelvic.markers)
        best = std::min(best, (tool.to_camera * m - c.marker.position).norm());
      sq += best * best;
      rim += c.rim_points;
    }
    std::cout << "z " << z << " mm: centre RMS error " << std::sqrt(sq / 4) << " mm, rim points "
              << rim << "\n";
    EXPECT_LT(std::sqrt(sq / 4), 2.0);
  }
}

// A coarse sensor sees no depth on a sphere at all (saturated, 2-3 px wide): its centre comes
// from the ring around the blob, which is mostly the tool's plate. With the default parameters
// the tracker puts such centres its reference's plate offset in front of that ring, not on the
// plate itself (9.75 mm too far for these tools).
TEST(MarkerCenters, TrackerPlacesRingFallbackCentresAboveThePlate) {
  std::mt19937_64 rng(23);
  const auto cam = camera::PinholeCamera::from_fov(224, 172, 62.0, 45.0);  // pmd-224 class
  const std::vector<MarkerGeometry> tools = {test::repo_geometry("pelvic-drf")};
  ASSERT_TRUE(tools[0].plate_offset);
  test::RenderParams rp;
  rp.saturation_cos = 0.0;  // the whole sphere saturates: no rim depth
  for (double z : {500.0, 700.0}) {
    const test::SceneTool tool{
        &tools[0], test::random_facing_pose(rng, z, z + 1, 20.0), {}, *tools[0].plate_offset};
    const auto img = test::render(cam, {tool}, {}, rng, rp);
    const auto cloud = camera::backproject(img.depth_mm, camera::RayTable(cam));
    DrfTracker tracker(tools, "pelvic-drf", cam);
    const DrfFrameResult r = tracker.process(img.amplitude, cloud, 0.0);
    ASSERT_EQ(r.centers.size(), 4u) << z;
    for (const auto& c : r.centers) {
      ASSERT_TRUE(c.ok) << c.reason;
      EXPECT_EQ(c.rim_points, 0);
      double best = 1e9;
      for (const auto& m : tools[0].markers)
        best = std::min(best, (tool.to_camera * m - c.marker.position).norm());
      std::cout << "z " << z << " mm: ring-fallback centre error " << best << " mm\n";
      EXPECT_LT(best, 3.0);
    }
  }
}

struct SequenceStats {
  std::vector<double> rot_raw, trans_raw, rot_filt, trans_filt;
  int frames_3plus = 0, identified = 0, wrong = 0, poorly_conditioned = 0;
};

// A hand-held camera sequence (smooth random motion of every tool in the camera frame) with
// markers hidden now and then and spurious bright discs, through the whole tracker.
SequenceStats run_sequence(int frames, bool spurious, std::uint64_t seed, double z_lo, double z_hi,
                           const test::RenderParams& rp = {},
                           const camera::PinholeCamera& cam = azure()) {
  std::mt19937_64 rng(seed);
  const std::vector<MarkerGeometry> tools = {test::repo_geometry("pelvic-drf"),
                                             test::repo_geometry("femoral-drf"),
                                             test::repo_geometry("pointer")};
  TrackerParams params;
  params.centers.depth_sigma = 1.5;
  params.centers.fallback_offset = 9.0;
  DrfTracker tracker(tools, "pelvic-drf", cam, params);
  std::vector<Eigen::Isometry3d> base;
  for (int k = 0; k < 3; ++k) {
    auto p = test::random_facing_pose(rng, z_lo, z_hi, 35.0);
    p.translation().x() = -180.0 + 180.0 * k;  // side by side in view
    p.translation().y() *= 0.5;
    base.push_back(p);
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SequenceStats st;
  for (int f = 0; f < frames; ++f) {
    const double t = f * 33.3;
    std::vector<test::SceneTool> scene;
    std::vector<Eigen::Isometry3d> truth;
    for (int k = 0; k < 3; ++k) {
      const double s = t * 1e-3;
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      motion.linear() = geometry::so3_exp(Eigen::Vector3d(
          0.08 * std::sin(1.3 * s + k), 0.08 * std::cos(0.9 * s), 0.1 * std::sin(0.7 * s)));
      motion.translation() =
          Eigen::Vector3d(20 * std::sin(0.8 * s), 15 * std::cos(1.1 * s), 30 * std::sin(0.5 * s));
      Eigen::Isometry3d pose = base[static_cast<std::size_t>(k)];
      pose.translation() += motion.translation();
      pose.linear() = motion.linear() * pose.linear();
      truth.push_back(pose);
      test::SceneTool tool{&tools[static_cast<std::size_t>(k)], pose, std::vector<bool>(4, false)};
      if (u(rng) < 0.2)
        tool.hidden[static_cast<std::size_t>(rng() % 4)] = true;  // a finger over one marker
      scene.push_back(tool);
    }
    std::vector<test::SpuriousDisc> discs;
    if (spurious) {
      const int n = static_cast<int>(rng() % 6);
      for (int k = 0; k < n; ++k)
        discs.push_back({{40 + u(rng) * 560, 40 + u(rng) * 496}, 1.5 + 4 * u(rng), 1.0});
    }
    const auto img = test::render(cam, scene, discs, rng, rp);
    const auto cloud = camera::backproject(img.depth_mm, camera::RayTable(cam));
    const DrfFrameResult r = tracker.process(img.amplitude, cloud, t);
    for (int k = 0; k < 3; ++k) {
      const ToolResult& tr = r.tools[static_cast<std::size_t>(k)];
      const auto& tt = truth[static_cast<std::size_t>(k)];
      ++st.frames_3plus;  // every tool shows at least three markers in this sequence
      if (tr.raw_to_camera) {
        const PoseError e = pose_error(*tr.raw_to_camera, tt);
        // A wrong correspondence puts the tool origin centimetres off; a right one with three
        // markers in a thin triangle may still tilt by degrees (its covariance says so).
        if (e.rotation_deg > 5.0) ++st.poorly_conditioned;
        if (e.translation_mm > 10.0) {
          std::cout << "wrong pose: frame " << f << " tool " << tr.name << " markers "
                    << tr.markers_used << " FRE " << tr.fre_mm << " error " << e.translation_mm
                    << " mm " << e.rotation_deg << " deg\n";
          ++st.wrong;
        } else {
          ++st.identified;
        }
      }
      if (k == 0 && tr.raw_to_camera && f >= 5) {
        const PoseError e = pose_error(*tr.raw_to_camera, tt);
        st.rot_raw.push_back(e.rotation_deg);
        st.trans_raw.push_back(e.translation_mm);
      }
      if (k == 0 && tr.status == TrackStatus::tracking && f >= 5) {
        const PoseError e = pose_error(tr.tool_to_camera, tt);
        st.rot_filt.push_back(e.rotation_deg);
        st.trans_filt.push_back(e.translation_mm);
      }
    }
  }
  return st;
}

void print(const char* what, const SequenceStats& s) {
  const auto rr = summarize(s.rot_raw), tr = summarize(s.trans_raw), rf = summarize(s.rot_filt),
             tf = summarize(s.trans_filt);
  std::cout << what << ": identified " << s.identified << " / " << s.frames_3plus
            << " tool-frames, wrong " << s.wrong << "; DRF raw rotation RMS " << rr.rms
            << " deg (p95 " << rr.p95 << ", max " << rr.max << "), translation RMS " << tr.rms
            << " mm (p95 " << tr.p95 << "); filtered rotation RMS " << rf.rms
            << " deg, translation RMS " << tf.rms << " mm\n";
}

TEST(DrfTrackerSynthetic, TwoDrfsAndAPointerWithHiddenMarkersAndSpuriousBlobs) {
  const SequenceStats s = run_sequence(60, true, 23, 550, 900);
  print("synthetic azure 550-900 mm, 3 tools, spurious blobs", s);
  EXPECT_EQ(s.wrong, 0);
  EXPECT_GE(s.identified, s.frames_3plus * 97 / 100);
  // The azure-nfov figures, here on the analytic scene (the simulator's are in the
  // acceptance test): rotation RMS <= 0.3 deg, translation RMS <= 1 mm.
  EXPECT_LE(summarize(s.rot_filt).rms, 0.3);
  EXPECT_LE(summarize(s.trans_filt).rms, 1.0);
}

// As the simulator models retro-reflectors: the whole sphere saturates (no rim depth), so the
// centres come from the plate behind them; with and without a systematic depth error.
TEST(DrfTrackerSynthetic, FullySaturatedSpheresAndDepthBias) {
  test::RenderParams rp;
  rp.saturation_cos = -1.0;
  const SequenceStats a = run_sequence(40, false, 24, 550, 900, rp);
  print("fully saturated spheres", a);
  EXPECT_EQ(a.wrong, 0);
  EXPECT_LE(summarize(a.rot_filt).rms, 0.3);
  EXPECT_LE(summarize(a.trans_filt).rms, 1.0);
  rp.depth_bias = 3.0;
  const SequenceStats b = run_sequence(40, false, 25, 550, 900, rp);
  print("fully saturated spheres, +3 mm depth bias", b);
  EXPECT_EQ(b.wrong, 0);
  EXPECT_LE(summarize(b.rot_filt).rms, 0.3);
  // Printed, not asserted: the uncorrected ToF bias passes partly into the translation
  // (calibration, issue 7, removes it).
}

// The thesis-class sensor (DESIGN.md: pmd-224, 224 x 172, ~62 x 45 deg): spheres of 1.3-2 px
// radius at 500-800 mm.
TEST(DrfTrackerSynthetic, Pmd224Class) {
  test::RenderParams rp;
  rp.saturation_cos = -1.0;
  rp.depth_sigma = 3.0;
  const SequenceStats s = run_sequence(60, false, 27, 500, 800, rp,
                                       camera::PinholeCamera::from_fov(224, 172, 62.0, 45.0));
  print("pmd-224 class, 500-800 mm, saturated spheres", s);
  EXPECT_EQ(s.wrong, 0);
  EXPECT_LE(summarize(s.rot_filt).rms, 0.8);
  EXPECT_LE(summarize(s.trans_filt).rms, 2.0);
}

TEST(ColorCue, FusesTheColourRayIntoTheCentre) {
  // A centre 4 mm off along its (uncertain) depth ray and 0.5 mm off across; the colour ray
  // through the truth, seen from 50 mm aside, pins the lateral error and most of the depth.
  const Eigen::Vector3d truth(20, -10, 700);
  const Eigen::Vector3d d = truth.normalized();
  MeasuredMarker m;
  m.position = truth + 4.0 * d + 0.5 * d.cross(Eigen::Vector3d::UnitX()).normalized();
  m.covariance =
      0.3 * 0.3 * (Eigen::Matrix3d::Identity() - d * d.transpose()) + 36.0 * d * d.transpose();
  const Eigen::Vector3d origin(-50, 0, 0);
  const MeasuredMarker f = fuse_color_ray(m, origin, truth - origin, 0.05);
  const Eigen::Vector3d u = (truth - origin).normalized();
  const Eigen::Vector3d off = f.position - origin;
  EXPECT_LT((off - off.dot(u) * u).norm(), 0.1);          // on the colour ray
  EXPECT_LT((f.position - truth).norm(), 1.5);            // depth improved from 4 mm
  EXPECT_LT(f.covariance.trace(), m.covariance.trace());  // and more certain
}

TEST(ColorCue, TrackerUsesColourBlobs) {
  std::mt19937_64 rng(26);
  camera::Rig rig;
  rig.depth = azure();
  rig.color = camera::PinholeCamera::from_fov(1280, 720, 90.0, 59.0);
  rig.depth_to_color = Eigen::Isometry3d::Identity();
  rig.depth_to_color.translation() = Eigen::Vector3d(-32, -2, 4);
  const std::vector<MarkerGeometry> tools = {test::repo_geometry("pelvic-drf")};
  const auto pose = test::random_facing_pose(rng, 650, 700, 30.0);
  test::RenderParams rp;
  rp.saturation_cos = -1.0;
  const auto img = test::render(rig.depth, {{&tools[0], pose, {}}}, {}, rng, rp);
  test::SceneTool in_color{&tools[0], rig.depth_to_color * pose, {}};
  const auto col16 = test::render(rig.color, {in_color}, {}, rng, rp).amplitude;
  ImageRgb color(col16.width, col16.height);
  for (std::size_t i = 0; i < col16.size(); ++i) {
    const auto g = static_cast<std::uint8_t>(col16.pixels[i] >> 8);
    color.pixels[i] = {g, g, g};
  }
  TrackerParams params;
  params.centers.fallback_offset = 9.0;
  DrfTracker with(tools, "pelvic-drf", rig.depth, params),
      without(tools, "pelvic-drf", rig.depth, params);
  const auto cloud = camera::backproject(img.depth_mm, camera::RayTable(rig.depth));
  const DrfFrameResult a = with.process(img.amplitude, cloud, color, rig, 0.0);
  const DrfFrameResult b = without.process(img.amplitude, cloud, 0.0);
  ASSERT_TRUE(a.raw_reference_to_camera && b.raw_reference_to_camera);
  EXPECT_EQ(a.color_confirmed, 4);
  const PoseError ea = pose_error(*a.raw_reference_to_camera, pose),
                  eb = pose_error(*b.raw_reference_to_camera, pose);
  std::cout << "one frame, saturated spheres at ~670 mm: with colour " << ea.rotation_deg
            << " deg / " << ea.translation_mm << " mm, without " << eb.rotation_deg << " deg / "
            << eb.translation_mm << " mm\n";
  EXPECT_LT(ea.translation_mm, 1.0);
  EXPECT_LT(ea.rotation_deg, 0.5);
}

TEST(PoseErrorStats, SummaryMatchesHandComputedValues) {
  const ErrorStats s = summarize({1.0, 2.0, 3.0, 4.0, 10.0});
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.max, 10.0);
  EXPECT_NEAR(s.rms, std::sqrt(130.0 / 5.0), 1e-12);
  EXPECT_NEAR(s.sd, std::sqrt(50.0 / 4.0), 1e-12);
  EXPECT_NEAR(s.p95, 4.0 + 0.8 * 6.0, 1e-12);
}

}  // namespace
}  // namespace tofnav::drf
