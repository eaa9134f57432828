#include "estimator/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "estimator/two_accel_geometry.hpp"

namespace cubed::estimator {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

bool finite(const Vec3& v) noexcept {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

struct Estimator::Measured {
  bool bad = false;             // some part of this sample must not be used: predict only
  bool accel_suspect = false;   // the pair failed a check the gyros may yet explain (a tap)
  bool gyro_saturated = false;  // a gyro was dropped for saturation (no rate from it)
  double accel_skew_s = 0;      // how far apart the two accelerometers' samples may be
  FusedMeasurement fused;       // what the filter may ingest
  Vec3 f1{}, f2{};              // calibrated specific forces (baseline mode)
};

Estimator::Estimator(const Params& params, const Calibration& calibration)
    : params_(params),
      calibration_(calibration),
      mu_(geometry::mu(params.r1_m, params.r2_m)),
      fused_(params),
      baseline_(params),
      model_(params) {
  if (std::string e = check(params); !e.empty()) throw std::invalid_argument(e);
  // The model's keys are range-checked by the loader (config/read_estimator.cpp); a direct
  // caller gets the same limits here, where the division by J would otherwise hide them.
  const ModelParams& mp = params.model;
  if (!(mp.inertia_kg_m2 > 0 && mp.inertia_kg_m2 <= 1)) {
    throw std::invalid_argument("estimator.model.inertia_kg_m2: expected (0, 1] kg m^2");
  }
  if (!(mp.mass_distance_kg_m > 0 && mp.mass_distance_kg_m <= 5)) {
    throw std::invalid_argument("estimator.model.mass_distance_kg_m: expected (0, 5] kg m");
  }
  if (!(mp.pivot_friction_nm_s >= 0 && mp.pivot_friction_nm_s <= 0.1)) {
    throw std::invalid_argument("estimator.model.pivot_friction_nm_s: expected [0, 0.1] N m s/rad");
  }
  if (!(mp.wheel_friction_nm_s >= 0 && mp.wheel_friction_nm_s <= 0.01)) {
    throw std::invalid_argument("estimator.model.wheel_friction_nm_s: expected [0, 0.01] N m s/rad");
  }
  if (!(mp.disturbance_psd_rad2_s5 > 0 && mp.disturbance_psd_rad2_s5 <= 1e6)) {
    throw std::invalid_argument("estimator.model.disturbance_psd_rad2_s5: expected (0, 1e6] (rad/s^2)^2/s");
  }
  if (!(mp.max_torque_nm > 0 && mp.max_torque_nm <= 50)) {
    throw std::invalid_argument("estimator.model.max_torque_nm: expected (0, 50] N m");
  }
  if (!(mp.max_wheel_speed_rad_s > 0 && mp.max_wheel_speed_rad_s <= 1e4)) {
    throw std::invalid_argument("estimator.model.max_wheel_speed_rad_s: expected (0, 1e4] rad/s");
  }
  if (std::string e = check(calibration); !e.empty()) {
    throw std::invalid_argument("calibration." + e);
  }
}

Output Estimator::update(const Input& in, const DriveInput& drive) noexcept {
  Output out;
  out.gravity_ratio = out.phi_acc = out.phi_ddot_tan = out.phi_dot_gyro = nan;
  Measured m;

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

  const double dt_s = advance_clock(in.edge_time_ns, m, out);
  Motion motion = predicted_motion();
  measure_accel_pair(in, f, usable, motion, m, out);
  measure_gyros(in, w, gyro_usable, motion, m, out);
  check_radial(f, usable, motion, m, out);

  switch (params_.mode) {
    case Mode::fused: run_fused(m, dt_s, out); break;
    case Mode::baseline: run_baseline(m, out); break;
    case Mode::model: run_model(m, dt_s, drive, out); break;
  }
  // What the next cycle's checks allow for: this estimate, from whichever mode made it (only
  // the fused filter carries a jerk).
  last_motion_.phi_dot = std::fabs(out.phi_dot);
  last_motion_.phi_ddot = std::fabs(out.phi_ddot);
  last_motion_.phi_dddot = params_.mode == Mode::fused ? std::fabs(fused_.state()(fused::phi_dddot)) : 0.0;
  last_gyro_bias_rad_s_ = out.gyro_bias_rad_s;
  return out;
}

// Time since the last edge (int64 ns: never 32-bit time arithmetic). Returns dt; a gap too long
// to extrapolate through asks for a restart.
double Estimator::advance_clock(int64_t edge_time_ns, Measured& m, Output& out) noexcept {
  double dt_s = params_.nominal_period_s;
  if (!initialised_) restart_ = true;
  if (have_edge_) {
    const int64_t dt_ns = edge_time_ns - last_edge_ns_;
    if (dt_ns <= 0) {
      // Not monotonic: this sample's time is wrong, keep the last good edge as reference.
      m.bad = true;
      out.status |= status::implausible;
    } else {
      dt_s = static_cast<double>(dt_ns) * 1e-9;
      if (dt_s > params_.max_gap_s) restart_ = true;
      last_edge_ns_ = edge_time_ns;
    }
  } else {
    have_edge_ = true;
    last_edge_ns_ = edge_time_ns;
  }
  return dt_s;
}

// The motion the checks must allow for: the last estimate's (update() keeps it, whatever the
// mode), which measure_accel_pair and measure_gyros widen by what this cycle's tangential
// difference and gyros show beyond it (a tap is in the measurements before the estimate knows).
Estimator::Motion Estimator::predicted_motion() const noexcept { return last_motion_; }

// The accelerometer pair: G, its plausibility (docs/physics.md §3), phi_acc, theta_acc, tangential.
void Estimator::measure_accel_pair(const Input& in, const Vec3 (&f)[2], const bool (&usable)[2], Motion& motion,
                                   Measured& m, Output& out) noexcept {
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
    out.status |= status::implausible;  // cleared again if the gyros explain it (judge())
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
void Estimator::measure_gyros(const Input& in, const Vec3 (&w)[2], const bool (&gyro_usable)[2], Motion& motion,
                              Measured& m, Output& out) noexcept {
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
void Estimator::check_radial(const Vec3 (&f)[2], const bool (&usable)[2], const Motion& motion, Measured& m,
                             Output& out) noexcept {
  if (!(usable[0] && usable[1]) || m.fused.gyro_count == 0 || m.accel_suspect) return;
  const double phi_dot = m.fused.phi_dot_gyro - last_gyro_bias_rad_s_;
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

// The bookkeeping both Kalman modes share: start only from a complete, plausible sample;
// predict and correct; judge the sample from what the correction found; count good and bad
// samples; restart after more than max_bad_samples bad in a row, or when the filter's numbers
// are no longer finite. Without a gyro (both saturated) phi_dot comes from the accelerometers
// alone: trust it only while the filter's own uncertainty of it stays small. Returns whether
// this sample is bad.
template <class Filter, class PredictCorrect>
bool Estimator::advance_filter(Filter& filter, int phi_dot_index, Measured& m, PredictCorrect&& predict_correct,
                               Output& out) noexcept {
  bool bad = m.bad;
  if (restart_) initialised_ = false;
  restart_ = false;
  if (!initialised_) {
    if (!bad && !m.accel_suspect && m.fused.has_accel) {
      filter.initialise(m.fused);
      initialised_ = filter.healthy();
      good_since_start_ = 1;
      bad_run_ = 0;
    } else {
      bad = true;
    }
  } else {
    bad = !judge(m, predict_correct(bad), out) || bad;
    last_gyro_count_ = bad ? 0 : m.fused.gyro_count;
    if (!filter.healthy()) {
      // A non-finite state or covariance would never recover by itself: start afresh.
      bad = true;
      initialised_ = false;
      filter.reset();
      out.status |= status::implausible;
    }
    if (!bad && good_since_start_ < params_.warmup_samples) ++good_since_start_;
    if (good_since_start_ >= params_.warmup_samples) converged_once_ = true;
  }
  if (bad) {
    ++bad_run_;
    if (bad_run_ > params_.max_bad_samples) initialised_ = false;  // re-converge from scratch
  } else {
    bad_run_ = 0;
  }
  if (!bad && m.fused.gyro_count == 0 && m.gyro_saturated &&
      !(std::sqrt(filter.covariance()(phi_dot_index, phi_dot_index)) <= params_.max_phi_dot_sigma_rad_s)) {
    bad = true;
  }
  out.bad_sample_run = bad_run_;
  return bad;
}

// A sample is good when every part the filter was given passed, or when the only failure is the
// accelerometer pair during a tap: the two gyros — checked against each other — report motion
// the prediction did not foresee, and the pulse's jerk, through the dies' sample skew, moves G
// (sample_timing.hpp). The filter then followed the gyros; the pair waits for the next sample.
// A lone accelerometer fault (a flipped bit) has no such motion in the gyros and stays flagged.
// A tap begins with a gyro surprise and lasts while the samples still surprise the filter (the
// gyros, or the tangential acceleration at the pulse's end); for its later samples two agreeing
// gyros suffice, since the filter has followed them and they surprise no more while the pulse
// still moves G. The excuse is short-lived and needs a filter that was on track: a pulse is over
// within a few samples (max_excused_samples excused per tap), and only a filter that ingested
// the gyros and a good sample just before can tell a tap from its own error (after a saturated
// fall the gyros' return is a surprise too, to a filter that is simply lost).
Excuse Estimator::excuse() const noexcept {
  if (excused_run_ >= params_.max_excused_samples || bad_run_ != 0 || last_gyro_count_ == 0) return Excuse::none;
  return in_tap_ ? Excuse::continuing : Excuse::on_surprise;
}

bool Estimator::judge(const Measured& m, const CorrectResult& r, Output& out) noexcept {
  const bool good = !m.bad && !r.gyro_rejected && (!r.accel_rejected || r.excused);
  if (!good) {
    in_tap_ = false;
    excused_run_ = 0;
    if (!m.bad) out.status |= status::implausible;
    return false;
  }
  if (r.excused) {
    in_tap_ = true;
    ++excused_run_;
    out.status &= ~status::implausible;
    return true;
  }
  in_tap_ = in_tap_ ? r.gyro_surprise || r.accel_surprise : r.gyro_surprise;
  if (!in_tap_) excused_run_ = 0;
  return true;
}

void Estimator::mark_warmup_and_validity(bool usable, Output& out) const noexcept {
  // A restart after a bad run (the jump-up's brake jolt saturates the accelerometers for a few
  // samples) keeps the learnt gyro bias, so it needs only a short re-convergence: the rise
  // that follows lasts ~200 ms, as long as a full warm-up.
  const uint32_t needed = converged_once_ ? std::min(params_.rewarmup_samples, params_.warmup_samples)
                                          : params_.warmup_samples;
  const bool warming = !initialised_ || good_since_start_ < needed;
  if (warming) out.status |= status::warming_up;
  if (usable && !warming) out.status |= status::valid;
}

void Estimator::run_fused(Measured& m, double dt_s, Output& out) noexcept {
  const bool bad = advance_filter(fused_, fused::phi_dot, m,
                                  [&](bool bad_sample) {
                                    fused_.predict(dt_s);
                                    return bad_sample ? CorrectResult{} : fused_.correct(m.fused, excuse());
                                  },
                                  out);
  const fused::State& x = fused_.state();
  out.phi = x(fused::phi);
  out.phi_dot = x(fused::phi_dot);
  out.phi_ddot = x(fused::phi_ddot);
  out.theta = fused_.theta();
  out.gyro_bias_rad_s = x(fused::gyro_bias);
  mark_warmup_and_validity(!bad, out);
}

void Estimator::run_baseline(Measured& m, Output& out) noexcept {
  // The baseline mode's phi_dot is the gyro's: with it saturated there is none. It has no gyro to
  // follow through a tap, so a suspect accelerometer pair is a bad sample here.
  bool bad = m.bad || m.accel_suspect || (m.gyro_saturated && m.fused.gyro_count == 0);
  if (restart_) {
    baseline_.reset();
    initialised_ = true;
    restart_ = false;
  }
  if (m.fused.gyro_count > 0 && !bad) last_phi_dot_gyro_ = m.fused.phi_dot_gyro;
  if (!bad && m.fused.has_accel) {
    // measure_accel_pair refused a G without x-y component, so the report's eq. 6
    // (docs/physics.md §8) is finite here; a result that is not (a calibration gone wrong) must
    // not enter the moving averages, where it would stay for good.
    const BaselineMode::Result r = baseline_.peek(m.f1, m.f2, last_phi_dot_gyro_);
    if (std::isfinite(r.phi) && std::isfinite(r.phi_dot) && std::isfinite(r.phi_ddot) && std::isfinite(r.theta)) {
      baseline_last_ = baseline_.push(r);
    } else {
      bad = true;
      out.status |= status::implausible;
    }
  }
  if (bad) {
    ++bad_run_;
    if (bad_run_ > params_.max_bad_samples) baseline_.reset();
  } else {
    bad_run_ = 0;
  }
  out.phi = baseline_last_.phi;
  out.phi_dot = baseline_last_.phi_dot;
  out.phi_ddot = baseline_last_.phi_ddot;
  out.theta = baseline_last_.theta;
  out.bad_sample_run = bad_run_;
  // The baseline mode's warm-up is its window filling (docs/physics.md §8).
  if (!baseline_.full()) out.status |= status::warming_up;
  if (!bad && baseline_.full()) out.status |= status::valid;
}

// The model filter, with run_fused's bookkeeping. A cycle without the drive inputs is predicted
// (T_M = 0) and reported stale, never valid. The inputs are clamped to what the motor can do
// ([estimator.model] max_torque_nm, max_wheel_speed_rad_s); a non-finite one counts as absent.
void Estimator::run_model(Measured& m, double dt_s, const DriveInput& raw_drive, Output& out) noexcept {
  DriveInput drive = raw_drive;
  if (!std::isfinite(drive.motor_torque_nm) || !std::isfinite(drive.wheel_speed_rad_s)) drive = DriveInput{};
  const ModelParams& mp = params_.model;
  drive.motor_torque_nm = std::clamp(drive.motor_torque_nm, -mp.max_torque_nm, mp.max_torque_nm);
  drive.wheel_speed_rad_s = std::clamp(drive.wheel_speed_rad_s, -mp.max_wheel_speed_rad_s, mp.max_wheel_speed_rad_s);
  const bool bad = advance_filter(model_, model::phi_dot, m,
                                  [&](bool bad_sample) {
                                    model_.predict(dt_s, drive);
                                    return bad_sample ? CorrectResult{} : model_.correct(m.fused, drive, excuse());
                                  },
                                  out);
  if (!drive.valid) out.status |= status::stale;
  const model::State& x = model_.state();
  out.phi = x(model::phi);
  out.phi_dot = x(model::phi_dot);
  out.phi_ddot = model_.phi_ddot(x, drive);
  out.theta = model_.theta();
  out.gyro_bias_rad_s = x(model::gyro_bias);
  mark_warmup_and_validity(!bad && drive.valid, out);
}

}  // namespace cubed::estimator
