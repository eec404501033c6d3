#include "nav/pivot.hpp"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/rigid.hpp"
#include "geometry/rotation.hpp"
#include "geometry/shape_fit.hpp"
#include "nav/hip_centre.hpp"

namespace tofnav::nav {
namespace {

/// Poses of a body whose point `fixed_in_body` stays at `fixed_in_reference` while the line
/// body origin -> fixed point tilts within a cone of `half_angle` about a base orientation and
/// the body spins about that line, with optional Gaussian noise on the translation (mm).
std::vector<Eigen::Isometry3d> pivoting(const Eigen::Vector3d& fixed_in_body,
                                        const Eigen::Vector3d& fixed_in_reference,
                                        double half_angle, int n, double noise,
                                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, noise > 0 ? noise : 1);
  const Eigen::Vector3d shaft = fixed_in_body.normalized();
  const Eigen::Vector3d e1 = geometry::any_orthogonal(shaft), e2 = shaft.cross(e1);
  const Eigen::Matrix3d base = geometry::rotation_from_uniform(0.3, 0.6, 0.2);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < n; ++i) {
    const double phase = 2 * M_PI * i / n;
    const Eigen::Vector3d tilt =
        half_angle * u(rng) * (std::cos(3 * phase) * e1 + std::sin(3 * phase) * e2);
    const Eigen::Matrix3d r =
        base * geometry::so3_exp(tilt) * geometry::so3_exp(shaft * 0.5 * std::sin(phase));
    Eigen::Vector3d t = fixed_in_reference - r * fixed_in_body;
    if (noise > 0) t += Eigen::Vector3d(g(rng), g(rng), g(rng));
    poses.push_back(geometry::make_rigid(r, t));
  }
  return poses;
}

const Eigen::Vector3d kTip(0.0, -180.0, 0.0);  // data/markers/pointer.json
const Eigen::Vector3d kPivot(12.0, -40.0, 310.0);

TEST(Pivot, ExactPosesGiveTheTipAndPivotExactly) {
  const auto poses = pivoting(kTip, kPivot, radians(30), 60, 0.0, 1);
  const PivotCalibration c = calibrate_pivot(poses);
  ASSERT_TRUE(c.ok) << c.problem;
  EXPECT_LT((c.tip_in_marker - kTip).norm(), 1e-9);
  EXPECT_LT((c.pivot_in_reference - kPivot).norm(), 1e-9);
  EXPECT_LT(c.rms, 1e-9);
  EXPECT_GT(c.rotation_range, radians(20));
}

TEST(Pivot, NoisyPosesAgreeWithASphereFitOfTheMarkerOrigins) {
  const double noise = 0.25;  // mm per axis on the marker frame position
  const auto poses = pivoting(kTip, kPivot, radians(30), 200, noise, 2);
  const PivotCalibration c = calibrate_pivot(poses);
  ASSERT_TRUE(c.ok) << c.problem;
  EXPECT_LT((c.tip_in_marker - kTip).norm(), 0.5);
  EXPECT_LT((c.pivot_in_reference - kPivot).norm(), 0.5);
  // The residual estimates the noise: sqrt(3) * 0.25 mm per pose, less the 6 fitted unknowns.
  EXPECT_NEAR(c.rms, std::sqrt(3.0) * noise, 0.1);
  // Independent route: the marker origins lie on a sphere about the pivot of radius |tip|.
  std::vector<Eigen::Vector3d> origins;
  for (const auto& p : poses) origins.push_back(p.translation());
  const geometry::SphereFit s = geometry::fit_sphere(origins);
  ASSERT_TRUE(s.ok);
  EXPECT_LT((s.sphere.center - c.pivot_in_reference).norm(), 1.5);
  EXPECT_NEAR(s.sphere.radius, c.tip_in_marker.norm(), 1.5);
}

TEST(Pivot, TooLittleMotionIsRefused) {
  const PivotCalibration small = calibrate_pivot(pivoting(kTip, kPivot, radians(4), 60, 0.1, 3));
  EXPECT_FALSE(small.ok);
  EXPECT_NE(small.problem.find("tilted only"), std::string::npos) << small.problem;
  const PivotCalibration few = calibrate_pivot(pivoting(kTip, kPivot, radians(30), 5, 0.1, 3));
  EXPECT_FALSE(few.ok);
  EXPECT_NE(few.problem.find("need at least"), std::string::npos);
}

TEST(Pivot, RotationAboutOneAxisOnlyIsRefused) {
  // Spinning about the shaft leaves the tip's position along the shaft undetermined.
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 60; ++i) {
    const Eigen::Matrix3d r = geometry::so3_exp(Eigen::Vector3d(0, 1.2 * i / 60.0, 0));
    poses.push_back(geometry::make_rigid(r, kPivot - r * kTip));
  }
  const PivotCalibration c = calibrate_pivot(poses);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.problem.find("one axis"), std::string::npos) << c.problem;
}

// ---- kinematic hip centre (seed 1.4) ----

TEST(HipCentre, SphereFitOfTheFemoralDrfFindsTheCentre) {
  const Eigen::Vector3d centre(80, -30, -75);        // in the pelvic reference frame
  const Eigen::Vector3d centre_in_femur(0, 0, 320);  // DRF 320 mm distal of the head
  const auto poses = pivoting(centre_in_femur, centre, radians(30), 300, 0.3, 4);
  const HipCentre h = kinematic_hip_centre(poses);
  ASSERT_TRUE(h.ok) << h.problem;
  EXPECT_LT((h.centre_in_reference - centre).norm(), 2.0)
      << "error " << (h.centre_in_reference - centre).norm() << " mm";
  EXPECT_NEAR(h.radius, 320, 2.0);
  EXPECT_LT(h.rms, 0.6);
  const HipCentre exact =
      kinematic_hip_centre(pivoting(centre_in_femur, centre, radians(30), 100, 0, 5));
  ASSERT_TRUE(exact.ok);
  EXPECT_LT((exact.centre_in_reference - centre).norm(), 1e-6);
}

TEST(HipCentre, SmallMotionOrAMovingPelvisIsRefused) {
  const Eigen::Vector3d centre(80, -30, -75), in_femur(0, 0, 320);
  HipCentre h = kinematic_hip_centre(pivoting(in_femur, centre, radians(6), 100, 0.3, 6));
  EXPECT_FALSE(h.ok);
  EXPECT_NE(h.problem.find("wider circle"), std::string::npos) << h.problem;
  auto poses = pivoting(in_femur, centre, radians(30), 100, 0.3, 7);
  for (std::size_t i = 50; i < poses.size(); ++i)
    poses[i].translation() += Eigen::Vector3d(0, 9, 0);
  h = kinematic_hip_centre(poses);
  EXPECT_FALSE(h.ok);
  EXPECT_NE(h.problem.find("moved"), std::string::npos) << h.problem;
}

// A pivot measured as pmd-224 measures it (thr scene, filtered poses with the distance
// correction): the pointer's pose in the camera with about 1.6 mm of tip scatter, the DRF's
// with about 1.4 mm at the tip's lever; both as left perturbations drawn from the covariances
// the filters report. The truth is the simulated tip and divot.
struct NoisyPivot {
  std::vector<Eigen::Isometry3d> pointer_to_reference;
  std::vector<double> tip_variances;  ///< from the covariances, at the true tip
};

NoisyPivot measured_pivot(const Eigen::Vector3d& tip, const Eigen::Vector3d& divot, int n,
                          std::uint64_t seed, double slip_mm = 0.0) {
  const std::vector<Eigen::Isometry3d> truth = pivoting(tip, divot, radians(25), n, 0, seed);
  std::mt19937_64 rng(seed + 1000);
  std::normal_distribution<double> g(0, 1);
  Eigen::Matrix<double, 6, 6> pointer_cov = Eigen::Matrix<double, 6, 6>::Zero();
  pointer_cov.diagonal() << 0.4, 0.4, 1.0, 3e-5, 3e-5, 3e-5;  // mm^2, rad^2
  Eigen::Matrix<double, 6, 6> reference_cov = Eigen::Matrix<double, 6, 6>::Zero();
  reference_cov.diagonal() << 0.1, 0.1, 0.3, 2e-5, 2e-5, 2e-5;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> lp(pointer_cov), lr(reference_cov);
  auto perturbed = [&](const Eigen::Isometry3d& pose,
                       const Eigen::LLT<Eigen::Matrix<double, 6, 6>>& l) {
    Eigen::Matrix<double, 6, 1> z;
    for (int k = 0; k < 6; ++k) z(k) = g(rng);
    const Eigen::Matrix<double, 6, 1> e = l.matrixL() * z;
    const Eigen::Matrix3d r = geometry::so3_exp(e.tail<3>());
    return geometry::make_rigid(r * pose.linear(), pose.translation() + e.head<3>());
  };
  // The DRF 150 mm beside the divot, 700 mm from the camera.
  const Eigen::Isometry3d reference_to_camera =
      geometry::make_rigid(geometry::rotation_from_uniform(0.7, 0.1, 0.4), {40, -30, 700});
  NoisyPivot out;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d to_reference = truth[i];
    if (i >= n / 2) to_reference.translation() += Eigen::Vector3d(slip_mm, 0, 0);
    const Eigen::Isometry3d pointer_to_camera = reference_to_camera * to_reference;
    const Eigen::Isometry3d ref_measured = perturbed(reference_to_camera, lr);
    const Eigen::Isometry3d ptr_measured = perturbed(pointer_to_camera, lp);
    out.pointer_to_reference.push_back(ref_measured.inverse() * ptr_measured);
    out.tip_variances.push_back(
        tip_variance(pointer_to_camera, pointer_cov, reference_to_camera, reference_cov, tip));
  }
  return out;
}

TEST(Pivot, TipVarianceMatchesMonteCarlo) {
  const Eigen::Vector3d tip(0, -180, 0), divot(20, 150, -10);
  const NoisyPivot p = measured_pivot(tip, divot, 4000, 7);
  const std::vector<Eigen::Isometry3d> truth = pivoting(tip, divot, radians(25), 4000, 0, 7);
  double scatter = 0, predicted = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    scatter += (p.pointer_to_reference[i] * tip - truth[i] * tip).squaredNorm();
    predicted += p.tip_variances[i];
  }
  EXPECT_NEAR(std::sqrt(scatter / predicted), 1.0, 0.05);
  EXPECT_GT(std::sqrt(predicted / truth.size()), 1.5);  // pmd-224's level, not azure's
}

TEST(Pivot, NoisySensorAcceptedOnItsOwnUncertaintyAndTipWithinItsSigma) {
  const Eigen::Vector3d tip(0, -180, 0), divot(20, 150, -10);
  double normalised = 0;
  int accepted = 0, above_fixed_limit = 0;
  const int trials = 40;
  for (int s = 0; s < trials; ++s) {
    const NoisyPivot p = measured_pivot(tip, divot, 30, 100 + s);
    PivotCalibration c = calibrate_pivot(p.pointer_to_reference);
    ASSERT_TRUE(c.ok) << c.problem;
    c.expected_rms = expected_pivot_rms(p.tip_variances);
    EXPECT_NEAR(c.rms / c.expected_rms, 1.0, 0.3);
    above_fixed_limit += c.rms > 1.0;
    accepted += pivot_rejection(c, 1.0).empty();
    normalised += (c.tip_in_marker - tip).squaredNorm() / (c.tip_sigma * c.tip_sigma);
  }
  EXPECT_EQ(above_fixed_limit, trials) << "a 1 mm residual limit rejects every such pivot";
  EXPECT_GE(accepted, trials - 2) << "99 % bound: at most a couple refused by chance";
  // tip_sigma is the fit's honest standard uncertainty: E[|error|^2 / sigma^2] = 1.
  EXPECT_NEAR(normalised / trials, 1.0, 0.35);
}

// A 10 mm slip halfway (4-5 x the tip scatter; a fit absorbs half of it) is refused; a slip
// within the noise is not detectable from 30 poses and moves the tip by about tip_sigma.
TEST(Pivot, SlippingTipIsNotExplainedByNoise) {
  const Eigen::Vector3d tip(0, -180, 0), divot(20, 150, -10);
  int accepted = 0;
  for (int s = 0; s < 20; ++s) {
    const NoisyPivot p = measured_pivot(tip, divot, 30, 300 + s, /*slip_mm=*/10.0);
    PivotCalibration c = calibrate_pivot(p.pointer_to_reference);
    ASSERT_TRUE(c.ok) << c.problem;
    c.expected_rms = expected_pivot_rms(p.tip_variances);
    EXPECT_FALSE(residual_explained_by_noise(c))
        << "rms " << c.rms << " expected " << c.expected_rms;
    accepted += pivot_rejection(c, 1.0).empty();
  }
  EXPECT_EQ(accepted, 0);
}

TEST(Pivot, WithoutUncertaintyTheFixedLimitStands) {
  const Eigen::Vector3d tip(0, -180, 0), divot(20, 150, -10);
  const NoisyPivot p = measured_pivot(tip, divot, 30, 5);
  const PivotCalibration c = calibrate_pivot(p.pointer_to_reference);  // expected_rms = 0
  ASSERT_TRUE(c.ok);
  EXPECT_GT(c.rms, 1.0);
  EXPECT_NE(pivot_rejection(c, 1.0).find("exceeds 1.00 mm"), std::string::npos);
}

}  // namespace
}  // namespace tofnav::nav
