// Offline design of the balancer's state-feedback gains: the cube linearised about upright
// (sim/plant.hpp's equations, Gajamohan et al., "The Cubli", IROS 2012, eq. 1-2),
// discretised with a zero-order hold over one loop period, and the discrete algebraic Riccati
// equation solved by fixed-point iteration (Franklin, Powell & Workman, "Digital Control of
// Dynamic Systems", §9.2). State x = [phi, phi_dot, psi_dot] (rad, rad/s, wheel relative to the
// body in rad/s), input u = T_M (N m on the wheel); the law is u = -K·x.
// Not real-time code: used by `cube-balancer-lqr` and the gain test.
#pragma once

#include <array>

#include <Eigen/Dense>

namespace cubed::balancer {

struct LinearPlant {
  double body_inertia_kg_m2;   // J = Θ_K + m_w l² (about the pivot, wheel as a point mass)
  double gravity_torque_nm;    // a = (m_K l_K + m_w l)·g, per rad of phi
  double wheel_inertia_kg_m2;  // Θ_w
  double pivot_friction_nm_s;  // C_b
  double wheel_friction_nm_s;  // C_w
};

struct Weights {
  // Bryson's rule: 1 / (largest acceptable value)².
  std::array<double, 3> q_diag;  // phi, phi_dot, psi_dot
  double r;                      // torque
};

struct Discrete {
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
};

// Continuous model matrices (dx/dt = A x + B u).
Eigen::Matrix3d continuous_a(const LinearPlant& p);
Eigen::Vector3d continuous_b(const LinearPlant& p);
// Zero-order hold over dt_s (series of the augmented matrix exponential, scaled and squared).
Discrete discretise(const LinearPlant& p, double dt_s);
// K (1x3) of the infinite-horizon discrete LQR. Throws std::runtime_error if it does not converge.
Eigen::RowVector3d lqr_gain(const Discrete& d, const Weights& w);
// Spectral radius of the closed loop when u acts one period late (the balancer commands after
// the sample is published; the simulated driver applies it at the next bus transfer):
// z = [x; u_prev], x+ = A x + B u_prev, u_prev+ = -K x.
double delayed_spectral_radius(const Discrete& d, const Eigen::RowVector3d& k);

}  // namespace cubed::balancer
