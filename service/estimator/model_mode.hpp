// The model-based mode (the commissioning report's proposal, docs/physics.md §5: once the
// system is identified, phi can be computed from the dynamics): an extended Kalman filter whose
// process model is the body equation cubeid identifies (clients/cubeid/dynamics_fit.hpp,
// sim/plant.hpp),
//   J·φ̈ = m l·g·sin φ − C_b·φ̇ − T_M + C_w·ψ̇   (+ J·d, an unmodelled acceleration)
// state x = [phi, phi_dot, d, gyro_bias], plus theta as the fused mode keeps it. Where the
// fused mode must infer φ̈ from the noisy tangential difference alone (a white-snap prior that
// lags torque steps), this one predicts it from φ, φ̇ and the motor's inputs; d (a random walk)
// takes up taps, the floor and model error. It therefore needs the wheel speed ψ̇ and the
// applied torque T_M each cycle (DriveInput): the motor driver reports them to the controller,
// not to this service, so on the cube it is a replay/offline mode until the balancer hands them
// over. Measurements as the fused mode: phi_acc and phi_ddot_tan jointly (their correlated
// noise, fused::accel_noise), the gyro rate with its bias, theta_acc.
// Fixed-size Eigen: nothing here allocates.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "estimator/fused.hpp"
#include "estimator/params.hpp"

namespace cubed::estimator {

// The motor driver's two values for this cycle (shm::MotorReport).
struct DriveInput {
  bool valid = false;            // false: not available this cycle (model mode predicts blind)
  double wheel_speed_rad_s = 0;  // ψ̇, wheel relative to the body
  double motor_torque_nm = 0;    // T_M applied over the interval ending at this edge
};

namespace model {
inline constexpr int state_size = 4;
using State = Eigen::Matrix<double, state_size, 1>;
using Covariance = Eigen::Matrix<double, state_size, state_size>;
enum Index : int { phi = 0, phi_dot = 1, disturbance = 2, gyro_bias = 3 };
}  // namespace model

class ModelFilter : public FilterCore<model::state_size> {
 public:
  explicit ModelFilter(const Params& params) noexcept;

  // φ̈ the model gives for this state and these inputs, disturbance included.
  double phi_ddot(const model::State& x, const DriveInput& drive) const noexcept;

  void initialise(const FusedMeasurement& m) noexcept;
  void predict(double dt_s, const DriveInput& drive) noexcept;
  // Applies each part of m that passes its gate (as FusedFilter::correct).
  CorrectResult correct(const FusedMeasurement& m, const DriveInput& drive, Excuse excuse) noexcept;
  // reset(), healthy(), theta(): filter_core.hpp.

  const model::State& state() const noexcept { return x_; }
  const model::Covariance& covariance() const noexcept { return P_; }

 private:
  Params params_;
  double a_, b_pivot_, b_wheel_, c_;  // φ̈ = a·sin φ − b_pivot·φ̇ + b_wheel·ψ̇ − c·T_M + d
  double gate2_;
  timing::Geometry geometry_;
};

}  // namespace cubed::estimator
