#include "drf/pose_filter.hpp"

#include <random>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "drf/chi_square.hpp"
#include "geometry/rotation.hpp"

namespace tofnav::drf {
namespace {

using Matrix12d = PoseFilter::Matrix12d;

Matrix6d diag_cov(double pos_sd, double rot_sd) {
  Matrix6d c = Matrix6d::Zero();
  c.diagonal().head<3>().setConstant(pos_sd * pos_sd);
  c.diagonal().tail<3>().setConstant(rot_sd * rot_sd);
  return c;
}

Vector6d sample(std::mt19937_64& rng, const Matrix6d& cov) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d z;
  for (int i = 0; i < 6; ++i) z[i] = n(rng);
  return Eigen::LLT<Matrix6d>(cov).matrixL() * z;
}

Eigen::Isometry3d perturb(const Eigen::Isometry3d& pose, const Vector6d& d) {
  Eigen::Isometry3d out = pose;
  out.translation() += d.head<3>();
  out.linear() = geometry::so3_exp(d.tail<3>()) * pose.linear();
  return out;
}

/// Pose error [dp; dtheta] of `estimate` w.r.t. `truth` (left perturbation).
Vector6d pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  Vector6d e;
  e.head<3>() = estimate.translation() - truth.translation();
  e.tail<3>() = geometry::so3_log(estimate.linear() * truth.linear().transpose());
  return e;
}

struct Truth {
  Eigen::Vector3d p, v, w;
  Eigen::Matrix3d r;
};

// Truth moves by the filter's own motion model: white acceleration noise of the stated
// densities, sampled exactly from the discrete-time covariance.
void step_truth(Truth& t, std::mt19937_64& rng, double dt, double qa, double qw) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix2d q;
  q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
  const Eigen::Matrix2d l = Eigen::LLT<Eigen::Matrix2d>(q).matrixL();
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector2d za(n(rng), n(rng));
    const Eigen::Vector2d da = std::sqrt(qa) * l * za;
    t.p[axis] += t.v[axis] * dt + da[0];
    t.v[axis] += da[1];
  }
  Eigen::Vector3d dtheta, dwv;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector2d zw(n(rng), n(rng));
    const Eigen::Vector2d d = std::sqrt(qw) * l * zw;
    dtheta[axis] = d[0];
    dwv[axis] = d[1];
  }
  t.r = geometry::so3_exp(dtheta) * geometry::so3_exp(t.w * dt) * t.r;
  t.w += dwv;
}

// NEES (Bar-Shalom, Li & Kirubarajan 2001, ch. 5.4): over N Monte Carlo runs, the mean of
// e^T P^-1 e at each time is chi-square(6N)/N under a consistent filter. Check the fraction of
// time steps inside the two-sided 95 % band and the time-averaged NEES.
TEST(PoseFilter, CovarianceIsConsistentOnSimulatedMotion) {
  PoseFilterParams params;
  params.acceleration_density = 2.0e4;        // mm^2/s^3
  params.angular_acceleration_density = 0.5;  // rad^2/s^3
  params.initial_velocity_sd = 100.0;
  params.initial_angular_velocity_sd = 0.5;
  params.max_noise_scale = 1.0;  // the plain Kalman filter: truth follows its model exactly
  const Matrix6d meas_cov = diag_cov(0.5, 0.004);
  const int runs = 40, steps = 300;
  const double dt_ms = 33.0;
  std::vector<double> nees_sum(steps, 0.0), nis_sum(steps, 0.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  int rejected = 0;
  for (int run = 0; run < runs; ++run) {
    PoseFilter filter(params);
    Truth t{{0, 0, 700},
            {n(rng) * 100, n(rng) * 100, n(rng) * 100},
            {n(rng) * 0.5, n(rng) * 0.5, n(rng) * 0.5},
            Eigen::Matrix3d::Identity()};
    for (int k = 0; k < steps; ++k) {
      if (k > 0)
        step_truth(t, rng, dt_ms * 1e-3, params.acceleration_density,
                   params.angular_acceleration_density);
      Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
      truth.linear() = t.r;
      truth.translation() = t.p;
      const auto z = perturb(truth, sample(rng, meas_cov));
      const PoseEstimate e = filter.update(k * dt_ms, z, meas_cov);
      rejected += !e.measurement_accepted;
      const Vector6d err = pose_error(e.pose, truth);
      nees_sum[static_cast<std::size_t>(k)] += err.dot(e.covariance.ldlt().solve(err));
      nis_sum[static_cast<std::size_t>(k)] += e.nis;
    }
  }
  const double lo = chi_square_quantile(0.025, 6.0 * runs) / runs;
  const double hi = chi_square_quantile(0.975, 6.0 * runs) / runs;
  int inside = 0, counted = 0;
  double mean = 0.0;
  for (int k = 10; k < steps; ++k) {  // after the start-up transient
    const double nees = nees_sum[static_cast<std::size_t>(k)] / runs;
    inside += nees >= lo && nees <= hi;
    mean += nees;
    ++counted;
  }
  mean /= counted;
  std::cout << "NEES: mean " << mean << " (6 expected), " << inside << " / " << counted
            << " steps inside the 95% band [" << lo << ", " << hi << "]\n";
  EXPECT_GE(inside, counted * 88 / 100);
  // The 0.9999 gate rejects 1 in 10^4 consistent measurements: ~1.2 of 12000 expected.
  EXPECT_LE(rejected, 8);
  // The time average over (steps - 10) x runs samples: chi-square(6 N T) / (N T), 99.9 % band.
  const double total = static_cast<double>(counted) * runs;
  EXPECT_GT(mean, chi_square_quantile(0.0005, 6.0 * total) / total);
  EXPECT_LT(mean, chi_square_quantile(0.9995, 6.0 * total) / total);
}

TEST(PoseFilter, GatesOutliersAndPredictsThroughOcclusions) {
  PoseFilterParams params;
  params.lost_after_ms = 300.0;
  PoseFilter filter(params);
  const Matrix6d cov = diag_cov(0.3, 0.003);
  std::mt19937_64 rng(12);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(10, -20, 800);
  const Eigen::Vector3d v(50, 0, -30);  // mm/s
  auto truth_at = [&](double t_ms) {
    Eigen::Isometry3d x = truth;
    x.translation() += v * t_ms * 1e-3;
    return x;
  };
  double t = 0.0;
  for (int k = 0; k < 60; ++k, t += 33.0) {
    const auto e = filter.update(t, perturb(truth_at(t), sample(rng, cov)), cov);
    ASSERT_EQ(e.status, TrackStatus::tracking);
  }
  // A 20 mm outlier is gated: not accepted, pose unaffected.
  Eigen::Isometry3d outlier = truth_at(t);
  outlier.translation().x() += 20.0;
  PoseEstimate e = filter.update(t, outlier, cov);
  EXPECT_FALSE(e.measurement_accepted);
  EXPECT_EQ(e.status, TrackStatus::unverified);
  EXPECT_GT(e.nis, chi_square_quantile(0.9999, 6));
  EXPECT_LT((e.pose.translation() - truth_at(t).translation()).norm(), 2.0);
  t += 33.0;
  // Occlusion: predictions with growing uncertainty, then lost.
  double last_trace = 0.0;
  for (; t <= 33.0 * 59 + 300.0; t += 33.0) {
    e = filter.predict(t);
    EXPECT_EQ(e.status, TrackStatus::unverified);
    const double tr = e.covariance.block<3, 3>(0, 0).trace();
    EXPECT_GT(tr, last_trace);
    last_trace = tr;
    EXPECT_LT((e.pose.translation() - truth_at(t).translation()).norm(), 5.0);  // velocity carried
  }
  e = filter.predict(t + 100.0);
  EXPECT_EQ(e.status, TrackStatus::lost);
  // A measurement after `lost` restarts the filter there.
  e = filter.update(t + 133.0, truth_at(t + 133.0), cov);
  EXPECT_EQ(e.noise_scale, 1.0);
  EXPECT_EQ(e.status, TrackStatus::tracking);
  EXPECT_TRUE(e.restarted);
}

TEST(PoseFilter, RestartsAfterAPersistentJump) {
  PoseFilterParams params;
  params.restart_after_rejections = 3;
  PoseFilter filter(params);
  const Matrix6d cov = diag_cov(0.3, 0.003);
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  a.translation() = Eigen::Vector3d(0, 0, 700);
  double t = 0;
  for (int k = 0; k < 30; ++k, t += 33) (void)filter.update(t, a, cov);
  Eigen::Isometry3d b = a;
  b.translation().y() += 40.0;  // the DRF was bumped
  // The first is gated out; the raised noise level or a restart takes the filter to the new
  // pose within restart_after_rejections + 1 frames.
  EXPECT_FALSE(filter.update(t, b, cov).measurement_accepted);
  t += 33;
  PoseEstimate e;
  for (int k = 0; k < 3; ++k, t += 33) e = filter.update(t, b, cov);
  EXPECT_EQ(e.status, TrackStatus::tracking);
  EXPECT_LT((e.pose.translation() - b.translation()).norm(), 1.0);
}

TEST(PoseFilter, StaticPoseNoiseShrinks) {
  PoseFilterParams params;
  params.acceleration_density = 100.0;
  params.angular_acceleration_density = 0.01;
  params.max_noise_scale = 1.0;
  PoseFilter filter(params);
  const Matrix6d cov = diag_cov(0.5, 0.005);
  std::mt19937_64 rng(13);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = geometry::so3_exp(Eigen::Vector3d(0.3, -0.2, 1.0));
  truth.translation() = Eigen::Vector3d(30, 40, 650);
  double raw = 0.0, filtered = 0.0;
  int n = 0;
  for (int k = 0; k < 400; ++k) {
    const auto z = perturb(truth, sample(rng, cov));
    const auto e = filter.update(k * 33.0, z, cov);
    if (k < 50) continue;
    raw += (z.translation() - truth.translation()).squaredNorm();
    filtered += (e.pose.translation() - truth.translation()).squaredNorm();
    ++n;
  }
  EXPECT_LT(std::sqrt(filtered / n), 0.6 * std::sqrt(raw / n));
}

// The camera's angular noise after one step from an exactly known, still state: the discrete
// white-acceleration covariance q_c [dt^3/3, dt^2/2; dt^2/2, dt] mapped by G = [[p]x; -I]
// (a camera rotation dw moves the tool by p x dw and turns it by -dw).
TEST(PoseFilter, CameraRotationNoiseHasTheClosedFormCovariance) {
  PoseFilterParams params;
  params.acceleration_density = 0.0;
  params.angular_acceleration_density = 0.0;
  params.camera_angular_acceleration_density = 2.0;
  params.initial_velocity_sd = 0.0;
  params.initial_angular_velocity_sd = 0.0;
  params.max_noise_scale = 1.0;
  PoseFilter filter(params);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = geometry::so3_exp(Eigen::Vector3d(0.4, -0.3, 2.0));
  pose.translation() = Eigen::Vector3d(100, -50, 800);
  (void)filter.update(0.0, pose, Matrix6d::Zero());
  const double dt = 0.033, qc = 2.0;
  (void)filter.predict(dt * 1e3);
  const Matrix12d& p = filter.state_covariance();
  const Eigen::Matrix3d px = geometry::skew(pose.translation());
  const double b[2][2] = {{dt * dt * dt / 3, dt * dt / 2}, {dt * dt / 2, dt}};
  // Blocks: 0 dp, 3 dv, 6 dtheta, 9 dw.
  for (int k = 0; k < 2; ++k)
    for (int l = 0; l < 2; ++l) {
      const double c = qc * b[k][l];
      const Eigen::Matrix3d pp = p.block<3, 3>(3 * k, 3 * l);
      const Eigen::Matrix3d pr = p.block<3, 3>(3 * k, 6 + 3 * l);
      const Eigen::Matrix3d rr = p.block<3, 3>(6 + 3 * k, 6 + 3 * l);
      EXPECT_LT((pp - c * px * px.transpose()).norm(), 1e-9 * (1.0 + (c * px * px).norm()));
      EXPECT_LT((pr - c * px * -Eigen::Matrix3d::Identity()).norm(), 1e-9 * (1.0 + c * px.norm()));
      EXPECT_LT((rr - c * Eigen::Matrix3d::Identity()).norm(), 1e-12);
    }
  // Rank 3: a rotation of the camera alone; dp + [p]x dtheta = 0 has no variance.
  Eigen::Matrix<double, 3, 12> a = Eigen::Matrix<double, 3, 12>::Zero();
  a.block<3, 3>(0, 0).setIdentity();
  a.block<3, 3>(0, 6) = px;
  const double pose_block = p.topLeftCorner<3, 3>().norm();
  EXPECT_LT((a * p * a.transpose()).norm(), 1e-9 * pose_block);
}

// A tool still in the world seen by a shaking camera (white angular acceleration of the camera,
// exactly the discrete model), its pose measured with a precise translation and a poor rotation
// (a coarse ToF sensor's plate tilt). The filter that knows the camera turns (and the tool
// hardly moves itself) recovers the rotation across the line of sight from the translation
// (0.3 mm at 800 mm is 0.02 deg) and beats, in expectation over seeds, the one that lets
// rotation and translation wander independently with the same variances; about the line of
// sight the translation says nothing and the two are alike. Its error stays consistent with its
// covariance.
TEST(PoseFilter, CameraRotationModelRecoversTheRotationFromTheTranslation) {
  const double qc = 0.001, dt_ms = 33.0, dt = dt_ms * 1e-3;
  const Eigen::Vector3d p0(60, -40, 800);
  PoseFilterParams independent;
  independent.angular_acceleration_density = qc;
  independent.acceleration_density = qc * p0.squaredNorm();
  independent.max_noise_scale = 1.0;
  // The camera starts at rest (and the filters know it): what the filters learn about the
  // motion, they learn from their process models.
  independent.initial_velocity_sd = 0.1;
  independent.initial_angular_velocity_sd = 1e-4;
  PoseFilterParams camera = independent;
  camera.angular_acceleration_density = 1e-6;
  camera.acceleration_density = 1.0;
  camera.camera_angular_acceleration_density = qc;
  const Matrix6d meas_cov = diag_cov(0.3, 1.0 * M_PI / 180.0);
  const int runs = 12, steps = 120;
  // Squared rotation errors across and along the line of sight: independent, camera model.
  double across_a = 0.0, along_a = 0.0, across_b = 0.0, along_b = 0.0, nees = 0.0;
  int counted = 0;
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix2d q;
  q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
  const Eigen::Matrix2d l = Eigen::LLT<Eigen::Matrix2d>(q).matrixL();
  for (int run = 0; run < runs; ++run) {
    std::mt19937_64 rng(100 + static_cast<std::uint64_t>(run));
    PoseFilter fa(independent), fb(camera);
    Eigen::Isometry3d tool0 = Eigen::Isometry3d::Identity();
    tool0.linear() = geometry::so3_exp(Eigen::Vector3d(2.9, 0.2, -0.1));
    tool0.translation() = p0;
    // Camera orientation (camera -> world, from the start) and angular velocity (camera frame).
    Eigen::Matrix3d rc = Eigen::Matrix3d::Identity();
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    for (int k = 0; k < steps; ++k) {
      if (k > 0) {
        Eigen::Vector3d dtheta, dw;
        for (int axis = 0; axis < 3; ++axis) {
          const Eigen::Vector2d d = std::sqrt(qc) * l * Eigen::Vector2d(n(rng), n(rng));
          dtheta[axis] = d[0];
          dw[axis] = d[1];
        }
        rc = rc * geometry::so3_exp(w * dt + dtheta);
        w += dw;
      }
      Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
      truth.linear() = rc.transpose() * tool0.linear();
      truth.translation() = rc.transpose() * tool0.translation();
      const auto z = perturb(truth, sample(rng, meas_cov));
      const PoseEstimate ea = fa.update(k * dt_ms, z, meas_cov);
      const PoseEstimate eb = fb.update(k * dt_ms, z, meas_cov);
      if (k < 20) continue;
      const Eigen::Vector3d sight = truth.translation().normalized();
      const Vector6d a = pose_error(ea.pose, truth), b = pose_error(eb.pose, truth);
      along_a += std::pow(a.tail<3>().dot(sight), 2);
      across_a += a.tail<3>().squaredNorm() - std::pow(a.tail<3>().dot(sight), 2);
      along_b += std::pow(b.tail<3>().dot(sight), 2);
      across_b += b.tail<3>().squaredNorm() - std::pow(b.tail<3>().dot(sight), 2);
      nees += b.dot(eb.covariance.ldlt().solve(b));
      ++counted;
    }
  }
  const auto deg = [&](double sq) { return std::sqrt(sq / counted) * 180.0 / M_PI; };
  nees /= counted;
  std::cout << "rotation RMS across / along the line of sight: independent " << deg(across_a)
            << " / " << deg(along_a) << " deg, camera model " << deg(across_b) << " / "
            << deg(along_b) << " deg (measured 1.0 deg per axis); camera-model NEES " << nees
            << " (6 expected)\n";
  EXPECT_LT(deg(across_b), 0.5 * deg(across_a));
  EXPECT_LT(deg(along_b), 1.2 * deg(along_a));
  EXPECT_GT(nees, 4.5);
  EXPECT_LT(nees, 7.5);
}

}  // namespace
}  // namespace tofnav::drf
