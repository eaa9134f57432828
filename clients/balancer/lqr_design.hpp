// Offline design of the balancer's state-feedback gains: the cube linearised about upright
// (sim/plant.hpp's equations, Gajamohan et al., "The Cubli", IROS 2012, eq. 1-2),
// discretised with a zero-order hold over one loop period, and the discrete algebraic Riccati
// equation solved by fixed-point iteration (Franklin, Powell & Workman, "Digital Control of
// Dynamic Systems", §9.2). State x = [phi, phi_dot, psi_dot] (rad, rad/s, wheel relative to the
// body in rad/s), input u = T_M (N m on the wheel); the law is u = -K·x.
// Not real-time code: used by `cube-balancer-lqr` and the gain test.
#pragma once

#include <array>
#include <complex>
#include <vector>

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
// That loop's matrix and its four poles (z).
Eigen::Matrix4d delayed_closed_loop(const Discrete& d, const Eigen::RowVector3d& k);
std::vector<std::complex<double>> delayed_poles(const Discrete& d, const Eigen::RowVector3d& k);

// Classical margins of the delayed loop, broken at the torque: L(z) = K (zI − A)⁻¹ B z⁻¹, the
// closed loop 1 + L = 0 (Franklin, Powell & Workman §7.5). The plant is unstable upright, so
// the gain margin has two sides: the loop stays stable for K scaled by any factor in
// [gain_low, gain_high] (found by the poles, not read off a Nyquist plot).
struct Margins {
  double gain_low = 0, gain_high = 0;
  double phase_margin_deg = 0;   // 180° + ∠L where |L| crosses 1 (the smallest, if several)
  double crossover_rad_s = 0;    // there
  double delay_margin_s = 0;     // extra delay the loop takes before that crossing goes unstable
  bool crossover_found = false;
};
Margins margins(const Discrete& d, const Eigen::RowVector3d& k, double dt_s);

// The delayed loop from phi0 at rest (phi_dot = psi_dot = 0, no torque pending), over duration_s.
struct TiltResponse {
  double peak_torque_nm = 0, peak_torque_s = 0;
  double peak_wheel_speed_rad_s = 0;
  double overshoot_rad = 0;      // largest excursion past upright, the other way
  double settle_s = -1;          // |phi| stays below 5 % of phi0 from here on (-1: not within duration_s)
};
TiltResponse tilt_response(const Discrete& d, const Eigen::RowVector3d& k, double phi0_rad, double dt_s,
                           double duration_s);

}  // namespace cubed::balancer
