#include "drf/pose_filter.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "drf/chi_square.hpp"
#include "geometry/rigid.hpp"
#include "geometry/rotation.hpp"

namespace tofnav::drf {
namespace {

// Right Jacobian of SO(3) (Chirikjian 2011): exp(a + d) ~= exp(a) exp(J_r(a) d).
Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& a) {
  const double t = a.norm();
  const Eigen::Matrix3d k = geometry::skew(a);
  if (t < 1e-8) return Eigen::Matrix3d::Identity() - 0.5 * k;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(t)) / (t * t) * k +
         (t - std::sin(t)) / (t * t * t) * k * k;
}

}  // namespace

PoseFilter::PoseFilter(const PoseFilterParams& params)
    : params_(params), gate_(chi_square_quantile(params.gate_probability, 6.0)) {}

void PoseFilter::reset() {
  initialised_ = false;
  status_ = TrackStatus::lost;
  rejections_ = 0;
}

void PoseFilter::start(double t_ms, const Eigen::Isometry3d& measured, const Matrix6d& covariance) {
  initialised_ = true;
  t_ms_ = last_measurement_ms_ = t_ms;
  p_pos_ = measured.translation();
  r_ = geometry::nearest_rotation(measured.linear());
  v_.setZero();
  w_.setZero();
  p_.setZero();
  // Index blocks: 0 dp, 3 dv, 6 dtheta, 9 dw.
  p_.block<3, 3>(0, 0) = covariance.block<3, 3>(0, 0);
  p_.block<3, 3>(0, 6) = covariance.block<3, 3>(0, 3);
  p_.block<3, 3>(6, 0) = covariance.block<3, 3>(3, 0);
  p_.block<3, 3>(6, 6) = covariance.block<3, 3>(3, 3);
  p_.block<3, 3>(3, 3) = std::pow(params_.initial_velocity_sd, 2) * Eigen::Matrix3d::Identity();
  p_.block<3, 3>(9, 9) =
      std::pow(params_.initial_angular_velocity_sd, 2) * Eigen::Matrix3d::Identity();
  rejections_ = 0;
  status_ = TrackStatus::tracking;
  accepted_ = restarted_ = true;
  nis_ = 0.0;
  noise_scale_.setOnes();
  used_scale_.setOnes();
}

void PoseFilter::propagate(double t_ms, const Eigen::Vector2d& noise_scale) {
  const double dt = (t_ms - t_ms_) * 1e-3;
  if (!(dt > 0.0)) return;
  const Eigen::Vector3d a = w_ * dt;
  const Eigen::Matrix3d phi = geometry::so3_exp(a);
  // Nominal motion.
  p_pos_ += v_ * dt;
  r_ = phi * r_;
  // Error-state transition: dp' = dp + dv dt; dtheta' = Phi (dtheta + J_r(w dt) dw dt).
  Matrix12d f = Matrix12d::Identity();
  f.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  f.block<3, 3>(6, 6) = phi;
  f.block<3, 3>(6, 9) = phi * right_jacobian(a) * dt;
  // Discrete white-noise acceleration (Bar-Shalom et al. 2001, eq. 6.2.3-8).
  Matrix12d q = Matrix12d::Zero();
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const auto block = [&](int i, double density) {
    const Eigen::Matrix3d id = density * Eigen::Matrix3d::Identity();
    q.block<3, 3>(i, i) = dt3 / 3.0 * id;
    q.block<3, 3>(i, i + 3) = dt2 / 2.0 * id;
    q.block<3, 3>(i + 3, i) = dt2 / 2.0 * id;
    q.block<3, 3>(i + 3, i + 3) = dt * id;
  };
  block(0, noise_scale[0] * params_.acceleration_density);
  block(6, noise_scale[1] * params_.angular_acceleration_density);
  // The camera's own angular acceleration noise, density q_c: a camera rotation dw maps to the
  // error state as dtheta = -dw, dp = [p]x dw (p' = exp(-dw) p ~ p + p x dw), the same for the
  // velocities, so its covariance is G (q_c B(dt) (x) I) G^T with G = [[p]x; -I] per derivative.
  const double qc = noise_scale[1] * params_.camera_angular_acceleration_density;
  if (qc > 0.0) {
    const Eigen::Matrix3d px = geometry::skew(p_pos_);
    const Eigen::Matrix3d g_pp = -px * px, g_pr = -px, g_rr = Eigen::Matrix3d::Identity();
    const double b[2][2] = {{dt3 / 3.0, dt2 / 2.0}, {dt2 / 2.0, dt}};
    for (int k = 0; k < 2; ++k)
      for (int l = 0; l < 2; ++l) {
        const double c = qc * b[k][l];
        q.block<3, 3>(3 * k, 3 * l) += c * g_pp;
        q.block<3, 3>(3 * k, 6 + 3 * l) += c * g_pr;
        q.block<3, 3>(6 + 3 * k, 3 * l) += c * g_pr.transpose();
        q.block<3, 3>(6 + 3 * k, 6 + 3 * l) += c * g_rr;
      }
  }
  p_ = f * p_ * f.transpose() + q;
  p_ = 0.5 * (p_ + p_.transpose());
  t_ms_ = t_ms;
}

PoseEstimate PoseFilter::estimate() const {
  PoseEstimate e;
  e.status = status_;
  e.t_ms = t_ms_;
  e.pose.linear() = r_;
  e.pose.translation() = p_pos_;
  e.velocity = v_;
  e.angular_velocity = w_;
  e.covariance.block<3, 3>(0, 0) = p_.block<3, 3>(0, 0);
  e.covariance.block<3, 3>(0, 3) = p_.block<3, 3>(0, 6);
  e.covariance.block<3, 3>(3, 0) = p_.block<3, 3>(6, 0);
  e.covariance.block<3, 3>(3, 3) = p_.block<3, 3>(6, 6);
  e.measurement_accepted = accepted_;
  e.restarted = restarted_;
  e.nis = nis_;
  e.ms_since_measurement = t_ms_ - last_measurement_ms_;
  e.noise_scale = used_scale_[0];
  e.rotation_noise_scale = used_scale_[1];
  return e;
}

PoseEstimate PoseFilter::predict(double t_ms) {
  accepted_ = restarted_ = false;
  nis_ = 0.0;
  if (!initialised_) {
    t_ms_ = t_ms;
    status_ = TrackStatus::lost;
    return estimate();
  }
  if (t_ms - t_ms_ > params_.max_step_ms) {
    reset();
    t_ms_ = t_ms;
    return estimate();
  }
  propagate(t_ms, noise_scale_);
  used_scale_ = noise_scale_;
  status_ = (t_ms - last_measurement_ms_ > params_.lost_after_ms) ? TrackStatus::lost
                                                                  : TrackStatus::unverified;
  return estimate();
}

PoseEstimate PoseFilter::update(double t_ms, const Eigen::Isometry3d& measured,
                                const Matrix6d& covariance) {
  if (!initialised_ || t_ms - t_ms_ > params_.max_step_ms ||
      t_ms - last_measurement_ms_ > params_.lost_after_ms) {
    start(t_ms, measured, covariance);
    return estimate();
  }
  // Innovation [p_m - p; log(R_m R^T)] of the prediction at level `scale`; H selects [dp; dtheta].
  const Eigen::Vector3d p0 = p_pos_, v0 = v_, w0 = w_;
  const Eigen::Matrix3d r0 = r_;
  const Matrix12d cov0 = p_;
  const double t0 = t_ms_;
  Eigen::Matrix<double, 6, 12> h = Eigen::Matrix<double, 6, 12>::Zero();
  h.block<3, 3>(0, 0).setIdentity();
  h.block<3, 3>(3, 6).setIdentity();
  Vector6d y;
  Matrix6d s;
  const auto predict_at = [&](const Eigen::Vector2d& scale) {
    p_pos_ = p0, v_ = v0, w_ = w0, r_ = r0, p_ = cov0, t_ms_ = t0;
    predict(t_ms);
    if (scale != noise_scale_) {
      p_pos_ = p0, v_ = v0, w_ = w0, r_ = r0, p_ = cov0, t_ms_ = t0;
      propagate(t_ms, scale);
      used_scale_ = scale;
    }
    y.head<3>() = measured.translation() - p_pos_;
    y.tail<3>() = geometry::so3_log(measured.linear() * r_.transpose());
    s = h * p_ * h.transpose() + covariance;
    nis_ = y.dot(s.ldlt().solve(y));
  };
  predict_at(noise_scale_);
  const double max_scale = std::max(1.0, params_.max_noise_scale);
  if (!(nis_ <= gate_) && params_.accept_manoeuvre_onset && noise_scale_.minCoeff() < max_scale) {
    const double nis_normal = nis_;
    predict_at(Eigen::Vector2d::Constant(max_scale));  // a manoeuvre onset?
    if (!(nis_ <= gate_)) {
      predict_at(noise_scale_);
      nis_ = nis_normal;
    }
  }
  if (!(nis_ <= gate_)) {
    ++rejections_;
    noise_scale_ = (noise_scale_ * params_.rejection_scale_step).cwiseMin(max_scale).cwiseMax(1.0);
    if (rejections_ > params_.restart_after_rejections) {
      start(t_ms, measured, covariance);
      return estimate();
    }
    return estimate();  // status from predict(): unverified or lost
  }
  const Eigen::LDLT<Matrix6d> sl(s);
  for (int half = 0; half < 2; ++half) {
    const Eigen::Vector3d yh = y.segment<3>(3 * half);
    const double nis3 = yh.dot(s.block<3, 3>(3 * half, 3 * half).ldlt().solve(yh));
    noise_scale_[half] = std::clamp(
        used_scale_[half] * std::pow(std::max(nis3, 1e-12) / 3.0, params_.adaptation_gain), 1.0,
        max_scale);
  }
  rejections_ = 0;
  const Eigen::Matrix<double, 12, 6> k = p_ * h.transpose() * sl.solve(Matrix6d::Identity());
  const Eigen::Matrix<double, 12, 1> dx = k * y;
  p_pos_ += dx.segment<3>(0);
  v_ += dx.segment<3>(3);
  r_ = geometry::nearest_rotation(geometry::so3_exp(dx.segment<3>(6)) * r_);
  w_ += dx.segment<3>(9);
  // Joseph form keeps P symmetric positive definite.
  const Matrix12d ikh = Matrix12d::Identity() - k * h;
  p_ = ikh * p_ * ikh.transpose() + k * covariance * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
  last_measurement_ms_ = t_ms;
  status_ = TrackStatus::tracking;
  accepted_ = true;
  return estimate();
}

}  // namespace tofnav::drf
