// The lab scene moves its clamped impactor to the next orientation between two frames'
// exposures: with the motion artefact on, the first frame of a block renders exactly as without
// it (no raw capture sees the old orientation), and the truth is the block's new pose.
#include <gtest/gtest.h>

#include "sim/simulator.hpp"

namespace tofnav::sim::test {
namespace {

sensor::Frame lab_frame(const char* preset_name, int index, bool motion) {
  SceneRequest req;
  req.scene = "lab";
  req.preset = preset_name;
  req.frames = 30;
  req.color = false;
  req.supersampling = 1;
  req.artefacts.motion = motion;
  auto scene = build_scene(req);
  if (!scene) throw std::runtime_error(scene.error());
  Renderer r(*scene, *preset(req.preset), render_options(req));
  return r.frame(index);
}

TEST(LabBlocks, TheFirstFrameOfABlockSeesNoOtherOrientation) {
  for (const char* p : {"azure-nfov", "pmd-224"}) {
    for (int index : {10, 20}) {
      const sensor::Frame still = lab_frame(p, index, false);
      const sensor::Frame captured = lab_frame(p, index, true);
      EXPECT_EQ(captured.depth.pixels, still.depth.pixels) << p << " frame " << index;
      EXPECT_EQ(captured.amplitude.pixels, still.amplitude.pixels) << p << " frame " << index;
      // The truth is the new block's pose: frame index + 1 holds the same one.
      const sensor::Frame next = lab_frame(p, index + 1, false);
      const auto& a = still.truth->objects.at("impactor").to_camera;
      const auto& b = next.truth->objects.at("impactor").to_camera;
      EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-9) << p << " frame " << index;
      const sensor::Frame before = lab_frame(p, index - 1, false);
      const auto& c = before.truth->objects.at("impactor").to_camera;
      EXPECT_GT((a.matrix() - c.matrix()).norm(), 1e-3) << p << " frame " << index;
    }
  }
}

}  // namespace
}  // namespace tofnav::sim::test
