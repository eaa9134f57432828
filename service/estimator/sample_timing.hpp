// What the dies' own sample instants do to the measurements (docs/estimator.md, "Sample
// timing"). Each die converts on its own clock (lsm9ds0/config_table.hpp sample_timing): a
// reading of age a is the specific force or rate at t − a, not at the edge t. To first order,
//   f_i(t − a) = f_i(t) − a·ḟ_i,  ḟ_x = r·φ⃛ − g·cosΘ·cos φ·φ̇,  ḟ_y = −g·cosΘ·sin φ·φ̇ − 2r·φ̇·φ̈
// (two_accel_geometry.hpp's f_x, f_y differentiated). Carried through G = f1 − μ·f2 and
// φ = atan2(−G_x, G_y) (dφ = (−cos φ·dG_x − sin φ·dG_y) / ((1 − μ)·g·cosΘ)), and through the
// tangential difference (f1_x − f2_x)/(r1 − r2), with ages a1, a2 of the two accelerometers:
//   φ_acc  = φ + [g·cosΘ·(μ·a2 − a1)·φ̇ + r1·(a2 − a1)·(2·sin φ·φ̇·φ̈ − cos φ·φ⃛)] / ((1 − μ)·g·cosΘ)
//   φ̈_tan = φ̈ + [(a2·r2 − a1·r1)·φ⃛ − g·cosΘ·cos φ·(a2 − a1)·φ̇] / (r1 − r2)
//   gyro   = φ̇ − a_g·φ̈ + ½·a_g²·φ⃛ + bias
// A sensor-2 accelerometer 1.25 ms late moves φ_acc by 0.9 mrad per rad/s of φ̇ (μ = 0.42):
// 0.05° at 1 rad/s, more than the filter's whole error budget while rocking. The filters use the
// expected ages in their measurement model and add what the ages' spread leaves unexplained,
// (∂h/∂a)²·var(a), to the measurement noise: in proportion to the motion, as it should be.
// Pure arithmetic, no allocation.
#pragma once

#include <cmath>

namespace cubed::estimator::timing {

struct Ages {
  double accel_s[2] = {0, 0};       // expected age of each accelerometer's conversion
  double accel_var_s2[2] = {0, 0};  // its variance (uniform over a width w: w²/12)
  double gyro_s = 0;                // of the gyro reading used (the mean of the fresh gyros)
  double gyro_var_s2 = 0;
};

struct Kinematics {
  double phi = 0, phi_dot = 0, phi_ddot = 0, phi_dddot = 0, theta = 0;
};

struct Geometry {
  double r1_m = 0, r2_m = 0, g_mps2 = 0;
};

// The accelerometer pair: shift of φ_acc and φ̈_tan from (φ, φ̈), its derivatives with respect
// to φ̇, φ̈ and φ⃛, and the covariance the ages' spread adds.
struct AccelShift {
  double phi_acc = 0, phi_ddot_tan = 0;
  double dphi_acc[3] = {0, 0, 0};       // ∂/∂(φ̇, φ̈, φ⃛)
  double dphi_ddot_tan[3] = {0, 0, 0};  // ∂/∂(φ̇, φ̈, φ⃛)
  double var[3] = {0, 0, 0};            // added (φ_acc, φ_acc), (φ̈_tan, φ̈_tan), (φ_acc, φ̈_tan)
};

inline AccelShift accel_shift(const Geometry& geo, const Ages& ages, const Kinematics& k) noexcept {
  const double mu = geo.r1_m / geo.r2_m;
  const double gc = geo.g_mps2 * std::cos(k.theta);
  const double d = (1.0 - mu) * gc;  // |G_xy| with the sign of (1 − μ)
  const double dr = geo.r1_m - geo.r2_m;
  const double s = std::sin(k.phi), c = std::cos(k.phi);
  const double a1 = ages.accel_s[0], a2 = ages.accel_s[1];
  AccelShift out;
  // φ_acc
  const double rate_coeff = gc * (mu * a2 - a1) / d;
  const double skew = geo.r1_m * (a2 - a1) / d;
  out.phi_acc = rate_coeff * k.phi_dot + skew * (2.0 * s * k.phi_dot * k.phi_ddot - c * k.phi_dddot);
  out.dphi_acc[0] = rate_coeff + skew * 2.0 * s * k.phi_ddot;
  out.dphi_acc[1] = skew * 2.0 * s * k.phi_dot;
  out.dphi_acc[2] = -skew * c;
  // φ̈_tan
  out.phi_ddot_tan = ((a2 * geo.r2_m - a1 * geo.r1_m) * k.phi_dddot - gc * c * (a2 - a1) * k.phi_dot) / dr;
  out.dphi_ddot_tan[0] = -gc * c * (a2 - a1) / dr;
  out.dphi_ddot_tan[2] = (a2 * geo.r2_m - a1 * geo.r1_m) / dr;
  // Spread: the derivatives with respect to each age, independent ages.
  const double r[2] = {geo.r1_m, geo.r2_m};
  const double weight_phi[2] = {-1.0, mu};  // G = f1 − μ·f2 ages as −a1·ḟ1 + μ·a2·ḟ2
  const double weight_tan[2] = {-1.0, 1.0};
  for (int i = 0; i < 2; ++i) {
    const double fx_dot = r[i] * k.phi_dddot - gc * c * k.phi_dot;
    const double fy_dot = -gc * s * k.phi_dot - 2.0 * r[i] * k.phi_dot * k.phi_ddot;
    const double dphi_da = weight_phi[i] * (-c * fx_dot - s * fy_dot) / d;
    const double dtan_da = weight_tan[i] * fx_dot / dr;
    out.var[0] += dphi_da * dphi_da * ages.accel_var_s2[i];
    out.var[1] += dtan_da * dtan_da * ages.accel_var_s2[i];
    out.var[2] += dphi_da * dtan_da * ages.accel_var_s2[i];
  }
  return out;
}

// The gyro reading: φ̇(t − a_g) ≈ φ̇ − a_g·φ̈ + ½·a_g²·φ⃛; spread adds φ̈²·var(a_g).
inline double gyro_shift(const Ages& ages, const Kinematics& k) noexcept {
  return -ages.gyro_s * k.phi_ddot + 0.5 * ages.gyro_s * ages.gyro_s * k.phi_dddot;
}
inline double gyro_shift_var(const Ages& ages, const Kinematics& k) noexcept {
  return k.phi_ddot * k.phi_ddot * ages.gyro_var_s2;
}

}  // namespace cubed::estimator::timing
