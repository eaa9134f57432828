#include "estimator/measurement.hpp"

#include <algorithm>
#include <cmath>

#include "estimator/two_accel_geometry.hpp"

namespace cubed::estimator {

namespace {

bool finite(const Vec3& v) noexcept {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

MeasurementStep::MeasurementStep(const Params& params, const Calibration& calibration) noexcept
    : params_(params), calibration_(calibration), mu_(geometry::mu(params.r1_m, params.r2_m)) {}

Measurement MeasurementStep::measure(const Input& in, const Motion& last, double gyro_bias_rad_s,
                                     Output& out) const noexcept {
  Measurement m;
  // --- Per sensor: usable at all this cycle? A saturated gyro costs only that gyro: the
  // jump-up's rise passes ±245 dps (~6 rad/s) while the accelerometers still read well, and G
  // and the tangential difference carry phi and phi_ddot (and so phi_dot) through it.
  bool usable[2];
  bool gyro_usable[2];
  Vec3 f[2], w[2];
  for (std::size_t s = 0; s < 2; ++s) {
    const SensorInput& si = in.sensor[s];
    const bool is_finite = finite(si.accel_mps2) && finite(si.gyro_rad_s);
    const bool accel_saturated = si.accel_saturated || (si.saturated && !si.gyro_saturated);
    if (si.saturated || si.accel_saturated || si.gyro_saturated) out.status |= status::saturated;
    if (si.ok && !is_finite) out.status |= status::implausible;
    usable[s] = si.ok && !accel_saturated && is_finite;
    gyro_usable[s] = usable[s] && !si.gyro_saturated;
    if (usable[s] && si.gyro_saturated) m.gyro_saturated = true;
    if (usable[s]) {
      out.status |= s == 0 ? status::sensor1_ok : status::sensor2_ok;
      f[s] = estimator::apply(calibration_.sensor[s].accel, si.accel_mps2);
      w[s] = estimator::apply(calibration_.sensor[s].gyro, si.gyro_rad_s);
    } else {
      m.bad = true;  // neither G nor the tangential difference exists without both sensors
    }
  }

  Motion motion = last;
  accel_pair(in, f, usable, motion, m, out);
  gyros(in, w, gyro_usable, motion, m, out);
  radial(f, usable, motion, gyro_bias_rad_s, m, out);
  return m;
}

// The accelerometer pair: G, its plausibility (docs/physics.md §3), phi_acc, theta_acc, tangential.
void MeasurementStep::accel_pair(const Input& in, const Vec3 (&f)[2], const bool (&usable)[2], Motion& motion,
                                 Measurement& m, Output& out) const noexcept {
  for (std::size_t s = 0; s < 2; ++s) {
    const SensorInput& si = in.sensor[s];
    m.fused.ages.accel_s[s] = si.accel_age_s;
    m.fused.ages.accel_var_s2[s] = si.accel_age_spread_s * si.accel_age_spread_s / 12.0;
  }
  if (!(usable[0] && usable[1])) return;
  const Vec3 G = geometry::gravity_difference(f[0], f[1], mu_);
  out.gravity_ratio = geometry::gravity_ratio(G, mu_, params_.g_mps2);
  out.phi_acc = geometry::phi_from_g(G, mu_);
  out.phi_ddot_tan = geometry::phi_ddot_tangential(f[0][0], f[1][0], params_.r1_m, params_.r2_m);
  motion.phi_ddot = std::max(motion.phi_ddot, std::fabs(out.phi_ddot_tan));
  m.f1 = f[0];
  m.f2 = f[1];
  // |G| is (1 − mu)·g for any motion of a rigid body, but only for simultaneous samples: a die
  // that converted up to one period apart adds mu·period·|f2'| (sample_timing.hpp).
  const double period[2] = {in.sensor[0].accel_age_spread_s, in.sensor[1].accel_age_spread_s};
  // The radial check allows the same skew; unknown timing (0) counts as one loop period.
  m.accel_skew_s = std::max(period[0], period[1]) > 0 ? std::max(period[0], period[1]) : params_.nominal_period_s;
  double skew_mps2 = 0;
  for (std::size_t s = 0; s < 2; ++s) {
    const double r = s == 0 ? params_.r1_m : params_.r2_m;
    const double f_dot = r * motion.phi_dddot + params_.g_mps2 * motion.phi_dot + 2.0 * r * motion.phi_dot * motion.phi_ddot;
    skew_mps2 += (s == 0 ? 1.0 : mu_) * period[s] * f_dot;
  }
  const double tolerance = params_.gravity_tolerance + skew_mps2 / (std::fabs(1.0 - mu_) * params_.g_mps2);
  // phi is undefined when G has no x-y component (the cube lying on a large face): a NaN-free
  // atan2 of noise must not pass as an angle.
  const double g_xy = std::hypot(G[0], G[1]) / (std::fabs(1.0 - mu_) * params_.g_mps2);
  if (!geometry::gravity_plausible(out.gravity_ratio, tolerance) || !(g_xy >= 0.5)) {
    m.accel_suspect = m.fused.accel_failed_checks = true;
    out.status |= status::implausible;  // cleared again if the gyros explain it (KalmanRun::judge)
    return;
  }
  if (in.sensor[0].accel_fresh && in.sensor[1].accel_fresh) {
    m.fused.has_accel = true;
    m.fused.phi_acc = out.phi_acc;
    m.fused.phi_ddot_tan = out.phi_ddot_tan;
    m.fused.theta_acc = geometry::theta_from_g(G, mu_);
  } else {
    out.status |= status::stale;
  }
}

// Gyros: phi_dot = −omega_z (docs/physics.md §4), mean of the fresh ones, cross-checked.
void MeasurementStep::gyros(const Input& in, const Vec3 (&w)[2], const bool (&gyro_usable)[2], Motion& motion,
                            Measurement& m, Output& out) const noexcept {
  double gyro[2], age[2], width[2];
  int count = 0;
  for (std::size_t s = 0; s < 2; ++s) {
    if (!gyro_usable[s]) continue;
    if (in.sensor[s].gyro_fresh) {
      age[count] = in.sensor[s].gyro_age_s;
      // Unknown timing (0) counts as the worst case: one loop period apart.
      width[count] = in.sensor[s].gyro_age_spread_s > 0 ? in.sensor[s].gyro_age_spread_s : params_.nominal_period_s;
      gyro[count++] = -w[s][2];
    } else {
      out.status |= status::stale;
    }
  }
  if (count == 2) {
    // A rigid body: both gyros see the same rate, up to noise, the chips' sensitivity mismatch
    // (a few % until a motion calibration fits them) and the change of rate between their
    // sample instants (|phi_ddot| times up to one period of the slower die). A flipped bit in
    // one shows up here.
    const double sigma = params_.gyro_noise_rad_s * std::sqrt(2.0);
    const double skew = motion.phi_ddot * std::max(width[0], width[1]);
    const double scale = params_.gyro_scale_tolerance * std::max(std::fabs(gyro[0]), std::fabs(gyro[1]));
    if (!(std::fabs(gyro[0] - gyro[1]) <= params_.innovation_gate_sigma * sigma + skew + scale)) {
      m.bad = true;
      out.status |= status::implausible;
    }
  }
  if (count > 0) {
    m.fused.gyro_count = count;
    m.fused.phi_dot_gyro = count == 2 ? 0.5 * (gyro[0] + gyro[1]) : gyro[0];
    m.fused.ages.gyro_s = count == 2 ? 0.5 * (age[0] + age[1]) : age[0];
    const double var0 = width[0] * width[0] / 12.0;
    m.fused.ages.gyro_var_s2 = count == 2 ? 0.25 * (var0 + width[1] * width[1] / 12.0) : var0;
    out.phi_dot_gyro = m.fused.phi_dot_gyro;
    motion.phi_dot = std::max(motion.phi_dot, std::fabs(m.fused.phi_dot_gyro));
  }
}

// Radial axes against the gyro (two_accel_geometry.hpp radial_difference). The tolerance adds
// gravity_tolerance of the centripetal term, its change over one period of clock skew, and the
// gravity term that skew leaves (g·|phi_dot|·period, sample_timing.hpp f_y').
void MeasurementStep::radial(const Vec3 (&f)[2], const bool (&usable)[2], const Motion& motion, double gyro_bias_rad_s,
                             Measurement& m, Output& out) const noexcept {
  if (!(usable[0] && usable[1]) || m.fused.gyro_count == 0 || m.accel_suspect) return;
  const double phi_dot = m.fused.phi_dot_gyro - gyro_bias_rad_s;
  const double expected = geometry::radial_difference(phi_dot, params_.r1_m, params_.r2_m);
  const double period = m.accel_skew_s;
  const double skew = (2.0 * std::fabs(phi_dot) * motion.phi_ddot * std::fabs(params_.r2_m - params_.r1_m) +
                       params_.g_mps2 * motion.phi_dot) * period;
  const double tolerance = params_.innovation_gate_sigma * std::sqrt(2.0) * params_.accel_noise_mps2 +
                           params_.gravity_tolerance * std::fabs(expected) + skew;
  if (!(std::fabs(f[0][1] - f[1][1] - expected) <= tolerance)) {
    m.accel_suspect = m.fused.accel_failed_checks = true;
    m.fused.has_accel = false;
    out.status |= status::implausible;
  }
}

}  // namespace cubed::estimator
