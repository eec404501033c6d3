// AcquisitionGate on axes and times in closed form: the motion gate's allowance, the
// confirmation by the previous frame, the weak acquisition, and what the gate measures from.
#include "pipeline/acquisition_gate.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace tofnav::pipeline {
namespace {

/// A unit axis `deg` degrees from +z, turned about +x.
Eigen::Vector3d axis_at(double deg) {
  const double a = deg * std::numbers::pi / 180.0;
  return {0.0, std::sin(a), std::cos(a)};
}

constexpr double kStrong = 0.95, kWeak = 0.8, kSeen = 0.6;

TEST(AcquisitionGate, TheFirstStrongPoseIsTakenAndTheNextFrameConfirmsIt) {
  AcquisitionGate gate{AcquisitionConfig{}};
  const auto first = gate.judge(axis_at(0), 0, true, kStrong, kSeen, false);
  EXPECT_EQ(first.refused, "");
  EXPECT_FALSE(first.confirmed);
  EXPECT_FALSE(first.axis_step_deg);
  // 33 ms later, 2.5 deg: within 1 + 60 x 0.033 = 3 deg.
  const auto next = gate.judge(axis_at(2.5), 33.3, true, kStrong, kSeen, false);
  EXPECT_EQ(next.refused, "");
  EXPECT_TRUE(next.confirmed);
  ASSERT_TRUE(next.axis_step_deg);
  EXPECT_NEAR(*next.axis_step_deg, 2.5, 1e-9);
  // Seen too little: taken, not shown.
  EXPECT_FALSE(gate.judge(axis_at(2.5), 66.7, true, kStrong, 0.29, false).confirmed);
}

TEST(AcquisitionGate, TheGateAllowsItsMarginPlusTheTurnRateTimesTheTime) {
  AcquisitionGate gate{AcquisitionConfig{}};  // 20 deg + 90 deg/s
  ASSERT_EQ(gate.judge(axis_at(0), 0, true, kStrong, kSeen, false).refused, "");
  gate.no_pose();
  // 500 ms later: 20 + 45 = 65 deg allowed.
  EXPECT_EQ(gate.judge(axis_at(66), 500, true, kStrong, kSeen, false).refused, "turn rate");
  EXPECT_EQ(gate.judge(axis_at(64), 500, true, kStrong, kSeen, false).refused, "");
  // Ungated (no reference): any turn.
  AcquisitionGate free{AcquisitionConfig{}};
  ASSERT_EQ(free.judge(axis_at(0), 0, false, kStrong, kSeen, false).refused, "");
  EXPECT_EQ(free.judge(axis_at(170), 33, false, kStrong, kSeen, false).refused, "");
}

TEST(AcquisitionGate, AWeakAcquisitionIsRefusedAndConfirmsNothing) {
  AcquisitionGate gate{AcquisitionConfig{}};
  EXPECT_EQ(gate.judge(axis_at(0), 0, true, kWeak, kSeen, false).refused, "acquisition");
  // The same weak pose again: it has nothing to agree with.
  const auto again = gate.judge(axis_at(0), 33, true, kWeak, kSeen, false);
  EXPECT_EQ(again.refused, "acquisition");
  EXPECT_FALSE(again.confirmed);
  // A weak pose the tracker confirmed over frames itself is taken.
  EXPECT_EQ(gate.judge(axis_at(0), 67, true, kWeak, kSeen, true).refused, "");
  // And one agreeing with the previous frame's pose is taken and confirmed.
  const auto agreeing = gate.judge(axis_at(0.5), 100, true, kWeak, kSeen, false);
  EXPECT_EQ(agreeing.refused, "");
  EXPECT_TRUE(agreeing.confirmed);
}

// thr-or (all artefacts): the impactor taken at frame 445, out of view, back at 484 as a weak
// acquisition 50 deg off the truth; the true poses at 487, 490 and 493 (14 deg from the one at
// 445) were refused as turns too fast from the weak one.
TEST(AcquisitionGate, TheGateMeasuresFromThePoseTakenNotFromAWeakAcquisition) {
  AcquisitionGate gate{AcquisitionConfig{}};
  ASSERT_EQ(gate.judge(axis_at(0), 14833, true, kStrong, kSeen, false).refused, "");
  gate.no_pose();
  EXPECT_EQ(gate.judge(axis_at(64), 16133, true, 0.78, kSeen, false).refused, "acquisition");
  const auto truth = gate.judge(axis_at(14), 16233, true, 0.94, kSeen, false);
  EXPECT_EQ(truth.refused, "");
  ASSERT_TRUE(truth.axis_step_deg);
  EXPECT_NEAR(*truth.axis_step_deg, 14, 1e-9);
}

TEST(AcquisitionGate, AfterARefusalByTheGateTheNextPoseHasNothingToAgreeWith) {
  AcquisitionGate gate{AcquisitionConfig{}};
  ASSERT_EQ(gate.judge(axis_at(0), 0, true, kStrong, kSeen, false).refused, "");
  EXPECT_EQ(gate.judge(axis_at(60), 33, true, kStrong, kSeen, false).refused, "turn rate");
  const auto after = gate.judge(axis_at(0.2), 67, true, kStrong, kSeen, false);
  EXPECT_EQ(after.refused, "");
  EXPECT_FALSE(after.confirmed);
}

}  // namespace
}  // namespace tofnav::pipeline
