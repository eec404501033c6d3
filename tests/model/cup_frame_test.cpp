// The model frame found from the shape: cup sphere, axis, symmetry (issue 22).
#include <cmath>

#include <gtest/gtest.h>

#include "model/cup_frame.hpp"
#include "sim/impactor.hpp"
#include "sim/shapes.hpp"
#include "variants.hpp"

namespace tofnav::model {
namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

TEST(CupFrame, TheBuiltInImpactorIsInItsFrame) {
  const FrameCheck c = check_frame(sim::impactor_mesh());
  ASSERT_TRUE(c.cup_found);
  EXPECT_NEAR(c.cup.radius, 26.0, 0.01);  // the outer dome, not the inner (22 mm)
  EXPECT_LT(c.centre_offset_mm, 0.01);
  EXPECT_LT(c.axis_angle_deg, 0.01);
  EXPECT_TRUE(c.frame_ok);
  EXPECT_TRUE(c.symmetric);
  EXPECT_LT(c.asymmetry_mm, 0.01);
  EXPECT_NEAR(c.length_mm, 26.0 + 370.0, 0.01);
}

TEST(CupFrame, OffCentreAndTiltedMeshesAreFoundWhereTheyWereMoved) {
  for (const Eigen::Isometry3d& pose : {test::off_centre_pose(), test::tilted_pose()}) {
    const FrameCheck c = check_frame(test::moved(sim::impactor_mesh(), pose));
    ASSERT_TRUE(c.cup_found);
    EXPECT_LT((c.centre - pose.translation()).norm(), 0.01);
    EXPECT_LT(angle_deg(c.axis, pose.linear() * Eigen::Vector3d::UnitZ()), 0.01);
    EXPECT_NEAR(c.centre_offset_mm, pose.translation().norm(), 0.01);
    EXPECT_FALSE(c.frame_ok);
    // The correction takes the moved mesh back onto the original up to a spin about Z.
    const Eigen::Isometry3d back = c.mesh_to_model * pose;
    EXPECT_LT(back.translation().norm(), 0.01);
    EXPECT_LT(angle_deg(back.linear() * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()), 0.01);
  }
}

TEST(CupFrame, TheAxisPointsFromTheCupWhicheverWayTheFileHasIt) {
  // Upside down: the cup at the top of the file's +Z.
  const Eigen::Isometry3d flipped(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  const FrameCheck c = check_frame(test::moved(sim::impactor_mesh(), flipped));
  ASSERT_TRUE(c.cup_found);
  EXPECT_NEAR(c.axis.z(), -1.0, 1e-6);
  EXPECT_NEAR(c.axis_angle_deg, 180.0, 1e-3);
}

TEST(CupFrame, HintsReplaceWhatIsFound) {
  FrameHints h;
  h.axis = Eigen::Vector3d(0, 1, 1);
  h.cup_centre = Eigen::Vector3d(1, 2, 3);
  const FrameCheck c = check_frame(sim::impactor_mesh(), h);
  EXPECT_TRUE(c.axis_given);
  EXPECT_TRUE(c.centre_given);
  EXPECT_NEAR(c.axis_angle_deg, 45.0, 1e-9);
  EXPECT_NEAR(c.centre_offset_mm, std::sqrt(14.0), 1e-9);
  EXPECT_TRUE((c.mesh_to_model * Eigen::Vector3d(1, 2, 3)).isZero(1e-9));
}

TEST(CupFrame, AShapeWithoutACupHasNoFrameAndAnAsymmetricOneIsSaidSo) {
  const FrameCheck box = check_frame(sim::box({20, 40, 300}));
  EXPECT_FALSE(box.cup_found);
  EXPECT_FALSE(box.frame_known);
  EXPECT_FALSE(box.symmetric);  // a 20 x 40 section is not round
  EXPECT_GT(box.asymmetry_mm, 5.0);
  // The impactor with a side grip.
  geometry::Mesh grip = sim::impactor_mesh();
  sim::append(grip, sim::box({60, 10, 20}, {40, 0, 150}));
  const FrameCheck g = check_frame(grip);
  EXPECT_TRUE(g.cup_found);
  EXPECT_FALSE(g.symmetric);
}

}  // namespace
}  // namespace tofnav::model
