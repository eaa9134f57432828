// What the fused and the model filter keep alike (fused.hpp, model_mode.hpp): the state x with
// its covariance P, the tilt Θ as a separate scalar filter with theta_acc's noise, and whether a
// gyro bias has been learnt; what a restart keeps of it, how a start seeds φ̇ from the gyros and
// Θ from the accelerometers, and what makes a filter unhealthy. Each filter adds its own process model and state layout.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace cubed::estimator {

template <int N>
class FilterCore {
 public:
  // theta_meas_var: theta_acc's variance (fused::theta_noise).
  explicit FilterCore(double theta_meas_var) noexcept : theta_meas_var_(theta_meas_var) {}

  // Forgets everything, the learnt gyro bias included (after numbers went non-finite).
  void reset() noexcept {
    x_.setZero();
    P_.setIdentity();
    theta_ = 0;
    theta_var_ = 1;
    bias_known_ = false;
  }
  // False when the state or covariance is no longer finite (the caller restarts the filter).
  bool healthy() const noexcept {
    return x_.allFinite() && P_.allFinite() && std::isfinite(theta_) && std::isfinite(theta_var_);
  }
  double theta() const noexcept { return theta_; }

 protected:
  // The bias's variance to restart from: a restart (after a bad run) keeps what was learnt about
  // the bias, not just its value; the first start takes the prior. Call before P_ is cleared.
  double restart_bias_var(int bias, double initial_sigma_rad_s) noexcept {
    const double var = bias_known_ ? P_(bias, bias) : initial_sigma_rad_s * initial_sigma_rad_s;
    bias_known_ = true;
    return var;
  }
  // φ̇ at a start: the mean of gyro_count gyros minus the bias, its uncertainty the bias's plus
  // the gyros' noise, anti-correlated with the bias; without a gyro unknown (1 rad/s), for the
  // accelerometers to pull in.
  void start_rate(int phi_dot, int bias, int gyro_count, double phi_dot_gyro, double gyro_noise_rad_s,
                  double bias_var) noexcept {
    if (gyro_count > 0) {
      x_(phi_dot) = phi_dot_gyro - x_(bias);
      P_(phi_dot, phi_dot) = bias_var + gyro_noise_rad_s * gyro_noise_rad_s / gyro_count;
      P_(phi_dot, bias) = P_(bias, phi_dot) = -bias_var;
    } else {
      P_(phi_dot, phi_dot) = 1.0;
    }
  }

  // Θ at a start: the accelerometers' reading, as certain as one reading is.
  void start_theta(double theta_acc) noexcept {
    theta_ = theta_acc;
    theta_var_ = theta_meas_var_;
  }

  Eigen::Matrix<double, N, 1> x_ = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, N> P_ = Eigen::Matrix<double, N, N>::Identity();
  double theta_ = 0, theta_var_ = 1;
  double theta_meas_var_;
  bool bias_known_ = false;  // initialise() ran before: x_ and P_ hold a bias estimate
};

}  // namespace cubed::estimator
