// Point-based (Horn) registration of the PLUS landmark phantom from the recorded stylus
// positions, against PLUS's own baseline result (PROVENANCE.md of pluslib-tracker-recordings).

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "drf/landmark_pivots.hpp"
#include "geometry/best_fit.hpp"
#include "geometry/rotation.hpp"
#include "io/plus_sequence.hpp"
#include "support/data.hpp"

namespace tofnav {
namespace {

Eigen::Matrix4d row_major(std::initializer_list<double> v) {
  Eigen::Matrix4d m;
  auto it = v.begin();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = *it++;
  return m;
}

TEST(PlusLandmarkRegistration, HornAgreesWithThePlusBaseline) {
  auto seq = io::read_plus_sequence(test::data_file(
      "pluslib-tracker-recordings/EightLandmarkPointsTrackedForPhantomRegistration.igs.mha"));
  ASSERT_TRUE(seq.ok()) << seq.error();
  // PlusDeviceSet_fCal_Sim_RecordPhantomLandmarks.xml: stylus calibration and landmarks.
  const Eigen::Matrix4d tip_to_stylus = row_major({0.997175, -0.0713837, -0.0233796, 108.565,  //
                                                   0.0714032, 0.997448, 0, 7.77385,            //
                                                   0.0233199, -0.00166938, 0.999727, 2.5389,   //
                                                   0, 0, 0, 1});
  const std::vector<Eigen::Vector3d> landmarks = {{104.3, 5, 20}, {104.3, 45, 20}, {104.3, 45, 0},
                                                  {104.3, -5, 0}, {-34.3, 45, 15}, {-34.3, -5, 20},
                                                  {-34.3, -5, 0}, {-34.3, 45, 0}};
  // PhantomRegistrationLandmarkDetection.results.xml: PLUS's Phantom -> Reference.
  Eigen::Isometry3d baseline;
  baseline.matrix() = row_major({-0.00479115, 0.00329566, -0.999983, 22.7064,  //
                                 -0.0127965, 0.999912, 0.00335674, -39.7536,   //
                                 0.999907, 0.0128124, -0.00474856, 25.6504,    //
                                 0, 0, 0, 1});

  std::vector<Eigen::Vector3d> tips;
  std::vector<Eigen::Matrix3d> stylus_rotation;
  for (const auto& f : seq->frames) {
    const auto ref = f.valid_transform("ReferenceToTracker");
    const auto sty = f.valid_transform("StylusToTracker");
    ASSERT_TRUE(ref && sty);
    const Eigen::Matrix4d tip = ref->inverse() * *sty * tip_to_stylus;
    tips.push_back(tip.block<3, 1>(0, 3));
    stylus_rotation.push_back(tip.topLeftCorner<3, 3>());
  }
  // A landmark is digitised by pivoting the stylus on it: the tip stays still while the stylus
  // turns. A stylus merely lying still (start and end of the recording) does not turn.
  for (const auto& g : drf::still_groups(tips, stylus_rotation))
    std::cout << "still group: frames " << g.first << "-" << g.last << " (" << g.frames << ") tip "
              << g.mean.transpose() << ", stylus turned " << g.pivot_deg << " deg\n";
  const std::vector<drf::StillGroup> groups = drf::pivot_groups(tips, stylus_rotation);
  ASSERT_EQ(groups.size(), landmarks.size());

  std::vector<Eigen::Vector3d> measured;
  for (const auto& g : groups) measured.push_back(g.mean);
  const geometry::RigidFit fit = geometry::horn_fit(landmarks, measured);
  ASSERT_TRUE(fit.ok);
  double worst = 0.0;
  for (const auto& x : landmarks) {
    worst = std::max(worst, (fit.source_to_target * x - baseline * x).norm());
  }
  const double dt = (fit.source_to_target.translation() - baseline.translation()).norm();
  const double dr =
      geometry::rotation_angle(fit.source_to_target.linear(), baseline.linear()) * 180.0 / M_PI;
  std::cout << "Horn FRE " << fit.rms
            << " mm (PLUS: 0.198); vs PLUS Phantom->Reference: translation " << dt
            << " mm, rotation " << dr << " deg, largest landmark displacement " << worst << " mm\n";
  EXPECT_LT(fit.rms, 0.5);
  EXPECT_LE(dt, 0.5);
  EXPECT_LE(worst, 0.5);
}

}  // namespace
}  // namespace tofnav
