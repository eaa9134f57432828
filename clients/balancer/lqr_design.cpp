#include "lqr_design.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace cubed::balancer {

Eigen::Matrix3d continuous_a(const LinearPlant& p) {
  // J·phi'' = a·phi − C_b·phi' + C_w·psi' − u;  Θ_w·(phi'' + psi'') = u − C_w·psi'  (plant.hpp)
  const double j = p.body_inertia_kg_m2, tw = p.wheel_inertia_kg_m2;
  Eigen::Matrix3d a;
  a << 0, 1, 0,
      p.gravity_torque_nm / j, -p.pivot_friction_nm_s / j, p.wheel_friction_nm_s / j,
      -p.gravity_torque_nm / j, p.pivot_friction_nm_s / j, -p.wheel_friction_nm_s * (1 / tw + 1 / j);
  return a;
}

Eigen::Vector3d continuous_b(const LinearPlant& p) {
  const double j = p.body_inertia_kg_m2, tw = p.wheel_inertia_kg_m2;
  return {0, -1 / j, 1 / tw + 1 / j};
}

Discrete discretise(const LinearPlant& p, double dt_s) {
  // exp([[A, B], [0, 0]]·dt) = [[Ad, Bd], [0, 1]]; scaling and squaring keeps the series short.
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = continuous_a(p) * dt_s;
  m.topRightCorner<3, 1>() = continuous_b(p) * dt_s;
  int squarings = 0;
  while (m.lpNorm<Eigen::Infinity>() > 0.05) {
    m /= 2;
    ++squarings;
  }
  Eigen::Matrix4d e = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
  for (int k = 1; k <= 12; ++k) {
    term = term * m / k;
    e += term;
  }
  for (int i = 0; i < squarings; ++i) e = e * e;
  return {e.topLeftCorner<3, 3>(), e.topRightCorner<3, 1>()};
}

Eigen::RowVector3d lqr_gain(const Discrete& d, const Weights& w) {
  const Eigen::Matrix3d q = Eigen::Vector3d(w.q_diag[0], w.q_diag[1], w.q_diag[2]).asDiagonal();
  Eigen::Matrix3d p = q;
  Eigen::RowVector3d k = Eigen::RowVector3d::Zero();
  for (int i = 0; i < 200000; ++i) {
    const double s = w.r + (d.b.transpose() * p * d.b)(0, 0);
    const Eigen::RowVector3d k_next = (d.b.transpose() * p * d.a) / s;
    const Eigen::Matrix3d p_next = q + d.a.transpose() * p * (d.a - d.b * k_next);
    const double change = (p_next - p).norm() / p_next.norm();
    p = 0.5 * (p_next + p_next.transpose());
    k = k_next;
    if (change < 1e-13) return k;
  }
  throw std::runtime_error("discrete Riccati iteration did not converge (weights or plant out of range?)");
}

Eigen::Matrix4d delayed_closed_loop(const Discrete& d, const Eigen::RowVector3d& k) {
  Eigen::Matrix4d z = Eigen::Matrix4d::Zero();
  z.topLeftCorner<3, 3>() = d.a;
  z.topRightCorner<3, 1>() = d.b;
  z.bottomLeftCorner<1, 3>() = -k;
  return z;
}

double delayed_spectral_radius(const Discrete& d, const Eigen::RowVector3d& k) {
  return Eigen::EigenSolver<Eigen::Matrix4d>(delayed_closed_loop(d, k)).eigenvalues().cwiseAbs().maxCoeff();
}

std::vector<std::complex<double>> delayed_poles(const Discrete& d, const Eigen::RowVector3d& k) {
  const Eigen::Vector4cd e = Eigen::EigenSolver<Eigen::Matrix4d>(delayed_closed_loop(d, k)).eigenvalues();
  return {e.data(), e.data() + e.size()};
}

namespace {

bool stable(const Discrete& d, const Eigen::RowVector3d& k, double factor) {
  return delayed_spectral_radius(d, factor * k) < 1.0;
}

// The edge of the stable range between a stable and an unstable factor, by bisection in log.
double stability_edge(const Discrete& d, const Eigen::RowVector3d& k, double inside, double outside) {
  for (int i = 0; i < 60; ++i) {
    const double mid = std::sqrt(inside * outside);
    (stable(d, k, mid) ? inside : outside) = mid;
  }
  return inside;
}

std::complex<double> loop_gain(const Discrete& d, const Eigen::RowVector3d& k, double omega, double dt_s) {
  const std::complex<double> z = std::polar(1.0, omega * dt_s);
  const Eigen::Matrix3cd m = z * Eigen::Matrix3cd::Identity() - d.a.cast<std::complex<double>>();
  const Eigen::Vector3cd x = m.partialPivLu().solve(d.b.cast<std::complex<double>>());
  return (k.cast<std::complex<double>>() * x)(0) / z;
}

}  // namespace

Margins margins(const Discrete& d, const Eigen::RowVector3d& k, double dt_s) {
  Margins m;
  if (!stable(d, k, 1.0)) return m;
  double lo = 1.0, hi = 1.0;
  while (lo > 1e-6 && stable(d, k, lo / 2)) lo /= 2;
  m.gain_low = lo > 1e-6 ? stability_edge(d, k, lo, lo / 2) : 0.0;
  while (hi < 1e6 && stable(d, k, hi * 2)) hi *= 2;
  m.gain_high = hi < 1e6 ? stability_edge(d, k, hi, hi * 2) : INFINITY;
  // |L| = 1 crossings on a log grid up to Nyquist, each refined by bisection.
  const double nyquist = M_PI / dt_s;
  constexpr int kPoints = 4000;
  double prev_w = 1e-3, prev_mag = std::abs(loop_gain(d, k, prev_w, dt_s));
  m.phase_margin_deg = INFINITY;
  for (int i = 1; i <= kPoints; ++i) {
    const double w = 1e-3 * std::pow(nyquist / 1e-3, static_cast<double>(i) / kPoints);
    const double mag = std::abs(loop_gain(d, k, w, dt_s));
    if ((prev_mag - 1) * (mag - 1) <= 0 && prev_mag != mag) {
      double a = prev_w, b = w;
      for (int j = 0; j < 60; ++j) {
        const double mid = std::sqrt(a * b);
        ((std::abs(loop_gain(d, k, mid, dt_s)) - 1) * (prev_mag - 1) > 0 ? a : b) = mid;
      }
      const double phase = std::arg(loop_gain(d, k, a, dt_s)) * 180.0 / M_PI;  // (−180, 180]
      const double pm = phase > 0 ? 180.0 - phase : 180.0 + phase;
      if (pm < m.phase_margin_deg) {
        m.phase_margin_deg = pm;
        m.crossover_rad_s = a;
        m.delay_margin_s = pm * M_PI / 180.0 / a;
        m.crossover_found = true;
      }
    }
    prev_w = w;
    prev_mag = mag;
  }
  return m;
}

TiltResponse tilt_response(const Discrete& d, const Eigen::RowVector3d& k, double phi0_rad, double dt_s,
                           double duration_s) {
  TiltResponse r;
  Eigen::Vector3d x(phi0_rad, 0, 0);
  double u_pending = 0;
  const auto steps = static_cast<int>(duration_s / dt_s);
  for (int i = 0; i < steps; ++i) {
    const double u = -(k * x)(0);  // commanded now, applied over the next period
    x = d.a * x + d.b * u_pending;
    u_pending = u;
    const double t = (i + 1) * dt_s;
    if (std::fabs(u) > std::fabs(r.peak_torque_nm)) {
      r.peak_torque_nm = u;
      r.peak_torque_s = i * dt_s;
    }
    r.peak_wheel_speed_rad_s = std::max(r.peak_wheel_speed_rad_s, std::fabs(x[2]));
    if (x[0] * phi0_rad < 0) r.overshoot_rad = std::max(r.overshoot_rad, std::fabs(x[0]));
    if (std::fabs(x[0]) > 0.05 * std::fabs(phi0_rad)) r.settle_s = -1;
    else if (r.settle_s < 0) r.settle_s = t;
  }
  return r;
}

}  // namespace cubed::balancer
