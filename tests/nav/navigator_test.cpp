#include "nav/navigator.hpp"

#include <random>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "nav/nav_fixtures.hpp"

namespace tofnav::nav {
namespace {

using fixtures::impactor_pose;
using fixtures::tracked_frame;

CupNavigator make_navigator(HipSide side = HipSide::right) {
  const Result<PelvicFrame> frame = make_pelvic_frame(fixtures::typical_landmarks());
  NavigationParams params;
  params.side = side;
  return CupNavigator(*frame, params);
}

TEST(Navigator, TrackedFreshPosesGiveCurrentAnglesOnBothSides) {
  for (HipSide side : {HipSide::right, HipSide::left}) {
    CupNavigator nav = make_navigator(side);
    const NavigationDisplay d =
        nav.update(tracked_frame(3, 1000, impactor_pose(radians(42), radians(18), side)));
    ASSERT_TRUE(d.is_current()) << d.reason;
    ASSERT_TRUE(d.reading);
    EXPECT_NEAR(degrees(d.reading->angles.radiographic_inclination), 42, 1e-9);
    EXPECT_NEAR(degrees(d.reading->angles.radiographic_anteversion), 18, 1e-9);
    EXPECT_TRUE(d.reading->opens_laterally);
    EXPECT_TRUE(d.reading->in_safe_zone);
    EXPECT_NEAR(degrees(d.reading->deviation.inclination), 2, 1e-9);
    EXPECT_NEAR(degrees(d.reading->deviation.anteversion), 3, 1e-9);
    EXPECT_LT((d.reading->centre_in_pelvis - fixtures::hip_centre_in_pelvis(side)).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(d.age_ms, 20.0);
    EXPECT_EQ(d.reading->frame_index, 3);
    EXPECT_TRUE(d.reason.empty());
  }
}

TEST(Navigator, TheWrongSideIsFlaggedAsOpeningMedially) {
  CupNavigator nav = make_navigator(HipSide::left);
  const NavigationDisplay d =
      nav.update(tracked_frame(0, 100, impactor_pose(radians(40), radians(15), HipSide::right)));
  ASSERT_TRUE(d.reading);
  EXPECT_FALSE(d.reading->opens_laterally);
}

TEST(Navigator, LostPosesShowTheLastReadingMarkedWithItsAge) {
  CupNavigator nav = make_navigator();
  nav.update(tracked_frame(0, 1000, impactor_pose(radians(40), radians(15), HipSide::right)));
  NavigationFrame f =
      tracked_frame(1, 1100, impactor_pose(radians(55), radians(30), HipSide::right));
  f.impactor_status = TrackStatus::lost;
  const NavigationDisplay d = nav.update(f);
  EXPECT_EQ(d.validity, Validity::lost);
  EXPECT_FALSE(d.is_current());
  ASSERT_TRUE(d.reading);
  EXPECT_EQ(d.reading->frame_index, 0);
  EXPECT_NEAR(degrees(d.reading->angles.radiographic_inclination), 40, 1e-9);
  EXPECT_DOUBLE_EQ(d.age_ms, 120.0);
  EXPECT_NE(d.reason.find("impactor lost"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("frame 0"), std::string::npos) << d.reason;
  EXPECT_FALSE(d.measured);
}

TEST(Navigator, UnverifiedDrfIsNeverCurrent) {
  CupNavigator nav = make_navigator();
  NavigationFrame f =
      tracked_frame(0, 1000, impactor_pose(radians(40), radians(15), HipSide::right));
  f.reference_status = TrackStatus::unverified;
  const NavigationDisplay d = nav.update(f);
  EXPECT_EQ(d.validity, Validity::unverified);
  EXPECT_FALSE(d.reading);
  EXPECT_NE(d.reason.find("DRF pose unverified"), std::string::npos) << d.reason;
  EXPECT_NE(d.reason.find("no reading yet"), std::string::npos) << d.reason;
}

TEST(Navigator, ADrfInDoubtGivesNoReadingAndKeepsTheLastOne) {
  CupNavigator nav = make_navigator();
  nav.update(tracked_frame(0, 1000, impactor_pose(radians(40), radians(15), HipSide::right)));
  NavigationFrame f =
      tracked_frame(1, 1033, impactor_pose(radians(50), radians(25), HipSide::right));
  f.reference_doubt = "the DRF may have moved on the bone (3.1 mm, 1.0 deg)";
  const NavigationDisplay d = nav.update(f);
  EXPECT_EQ(d.validity, Validity::unverified);
  EXPECT_FALSE(d.measured) << "nothing is measured through a DRF in doubt";
  ASSERT_TRUE(d.reading);
  EXPECT_EQ(d.reading->frame_index, 0);
  EXPECT_NE(d.reason.find("may have moved on the bone"), std::string::npos) << d.reason;
  ASSERT_TRUE(nav.last_reading());
  EXPECT_EQ(nav.last_reading()->frame_index, 0);
}

TEST(Navigator, OldPosesAreStaleButStillShownWithTheirAge) {
  CupNavigator nav = make_navigator();
  const NavigationDisplay d = nav.update(
      tracked_frame(0, 1000, impactor_pose(radians(40), radians(15), HipSide::right), 250.0));
  EXPECT_EQ(d.validity, Validity::stale);
  ASSERT_TRUE(d.reading);
  EXPECT_DOUBLE_EQ(d.age_ms, 250.0);
  EXPECT_NE(d.reason.find("250 ms old (max 200 ms)"), std::string::npos) << d.reason;
  // Exactly at the limit it is still current.
  const NavigationDisplay edge = nav.update(
      tracked_frame(1, 2000, impactor_pose(radians(40), radians(15), HipSide::right), 200.0));
  EXPECT_TRUE(edge.is_current()) << edge.reason;
}

TEST(Navigator, PosesFromDifferentTimesOrTheFutureAreNotAReading) {
  CupNavigator nav = make_navigator();
  NavigationFrame f =
      tracked_frame(0, 1000, impactor_pose(radians(40), radians(15), HipSide::right));
  f.reference_t_ms = f.impactor_t_ms - 150;
  NavigationDisplay d = nav.update(f);
  EXPECT_EQ(d.validity, Validity::stale);
  EXPECT_FALSE(d.reading);
  EXPECT_NE(d.reason.find("150 ms apart"), std::string::npos) << d.reason;
  f = tracked_frame(1, 1000, impactor_pose(radians(40), radians(15), HipSide::right));
  f.impactor_t_ms = 1040;
  d = nav.update(f);
  EXPECT_EQ(d.validity, Validity::unverified);
  EXPECT_NE(d.reason.find("in the future"), std::string::npos) << d.reason;
}

TEST(Navigator, ANonRigidPoseIsUnverified) {
  CupNavigator nav = make_navigator();
  NavigationFrame f =
      tracked_frame(0, 1000, impactor_pose(radians(40), radians(15), HipSide::right));
  f.impactor_to_reference.matrix()(0, 0) *= 1.5;
  NavigationDisplay d = nav.update(f);
  EXPECT_EQ(d.validity, Validity::unverified);
  EXPECT_NE(d.reason.find("not rigid"), std::string::npos) << d.reason;
  f.impactor_to_reference.matrix()(0, 0) = NAN;
  d = nav.update(f);
  EXPECT_EQ(d.validity, Validity::unverified);
}

TEST(Navigator, ValidityNamesRoundTrip) {
  for (Validity v :
       {Validity::current, Validity::stale, Validity::unverified, Validity::lost, Validity::none}) {
    EXPECT_EQ(validity_from(to_string(v)), v);
  }
}

// Whatever the sequence of statuses and timings, a display is current only when this frame's
// two poses are tracking, rigid, fresh and simultaneous; a non-current display shows an older
// (or this frame's stale) reading with its true age.
RC_GTEST_PROP(Navigator, NothingStaleOrUnverifiedIsShownAsCurrent, (std::uint64_t seed)) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> status(0, 5);
  std::uniform_real_distribution<double> latency(-5, 320), angle(20, 60);
  CupNavigator nav = make_navigator();
  const NavigationParams& p = nav.params();
  double t = 0.0;
  for (int i = 0; i < 60; ++i) {
    t += 33.3;
    NavigationFrame f;
    f.frame_index = i;
    f.t_ms = t;
    f.impactor_to_reference =
        impactor_pose(radians(angle(rng)), radians(angle(rng) - 30), HipSide::right);
    const auto pick = [&]() {
      const int s = status(rng);
      return s <= 3 ? TrackStatus::tracking : s == 4 ? TrackStatus::lost : TrackStatus::unverified;
    };
    f.impactor_status = pick();
    f.reference_status = pick();
    f.impactor_t_ms = t - latency(rng);
    f.reference_t_ms = t - latency(rng);
    const NavigationDisplay d = nav.update(f);
    const double oldest = std::min(f.impactor_t_ms, f.reference_t_ms);
    if (d.is_current()) {
      RC_ASSERT(f.impactor_status == TrackStatus::tracking);
      RC_ASSERT(f.reference_status == TrackStatus::tracking);
      RC_ASSERT(t - f.impactor_t_ms <= p.max_age_ms && t - f.reference_t_ms <= p.max_age_ms);
      RC_ASSERT(t - std::max(f.impactor_t_ms, f.reference_t_ms) >= -1.0);
      RC_ASSERT(std::abs(f.impactor_t_ms - f.reference_t_ms) <= p.max_skew_ms);
      RC_ASSERT(d.reading && d.reading->frame_index == i);
      RC_ASSERT(d.reading->t_ms == oldest);
      RC_ASSERT(d.age_ms <= p.max_age_ms);
      RC_ASSERT(d.reason.empty());
    } else {
      RC_ASSERT(!d.reason.empty());
      if (d.reading) {
        RC_ASSERT(d.reading->frame_index <= i);
        RC_ASSERT(d.age_ms == t - d.reading->t_ms);
      }
    }
  }
}

}  // namespace
}  // namespace tofnav::nav

namespace tofnav::nav {
namespace {

TEST(Navigator, ComposesImpactorToReferenceFromCameraPoses) {
  const Eigen::Isometry3d reference_to_camera = fixtures::pelvis_to_reference();  // any rigid
  const Eigen::Isometry3d impactor_to_reference =
      fixtures::impactor_pose(radians(40), radians(15), HipSide::right);
  const Eigen::Isometry3d impactor_to_camera = reference_to_camera * impactor_to_reference;
  EXPECT_LT((compose_impactor_to_reference(impactor_to_camera, reference_to_camera).matrix() -
             impactor_to_reference.matrix())
                .norm(),
            1e-9);
}

}  // namespace
}  // namespace tofnav::nav
