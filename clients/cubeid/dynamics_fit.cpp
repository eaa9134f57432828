#include "dynamics_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "offline/least_squares.hpp"

namespace cubed::cubeid {
namespace {

constexpr int kJackknifeBlocks = 10;

bool in_model(const IdSample& s, const FitOptions& o) {
  const bool finite = std::isfinite(s.phi) && std::isfinite(s.phi_dot) && std::isfinite(s.wheel_speed) &&
                      std::isfinite(s.torque_nm);
  return finite && s.usable && !s.brake && std::fabs(s.phi) <= o.max_phi_rad;
}

// The sampling interval: the median of the positive steps between rows.
int64_t nominal_interval_ns(const std::vector<IdSample>& samples) {
  std::vector<int64_t> steps;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const int64_t dt = samples[i].t_ns - samples[i - 1].t_ns;
    if (dt > 0) steps.push_back(dt);
  }
  if (steps.empty()) return 0;
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid;
}

struct Windows {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  std::size_t samples_used = 0;
};

// One row per window [i, j]: y = φ̇_j − φ̇_i, x = [∫sin φ, −Δφ, ∫ψ̇, −∫T_M].
Windows integrate_windows(const std::vector<IdSample>& s, const FitOptions& o) {
  const int64_t interval = nominal_interval_ns(s);
  std::vector<std::array<double, 5>> rows;
  std::size_t used = 0;
  if (interval > 0) {
    const auto length = static_cast<std::size_t>(std::max<int64_t>(1, (o.window_ns + interval / 2) / interval));
    std::size_t start = 0;  // first sample of the open window
    for (std::size_t k = 0; k < s.size(); ++k) {
      const bool joins = k > start && in_model(s[k], o) && s[k].t_ns - s[k - 1].t_ns > 0 &&
                         2 * (s[k].t_ns - s[k - 1].t_ns) <= 3 * interval;
      if (k == start) {
        if (!in_model(s[k], o)) start = k + 1;
        continue;
      }
      if (!joins) {
        start = in_model(s[k], o) ? k : k + 1;
        continue;
      }
      if (k - start < length) continue;
      std::array<double, 5> r{0, -(s[k].phi - s[start].phi), 0, 0, s[k].phi_dot - s[start].phi_dot};
      for (std::size_t m = start + 1; m <= k; ++m) {
        const double dt = static_cast<double>(s[m].t_ns - s[m - 1].t_ns) * 1e-9;
        r[0] += 0.5 * (std::sin(s[m].phi) + std::sin(s[m - 1].phi)) * dt;
        r[2] += 0.5 * (s[m].wheel_speed + s[m - 1].wheel_speed) * dt;
        r[3] -= s[m].torque_nm * dt;  // applied over the interval that ended at sample m
      }
      rows.push_back(r);
      used += length;
      start = k;  // the next window starts where this one ended
    }
  }
  Windows w;
  w.x.resize(static_cast<Eigen::Index>(rows.size()), 4);
  w.y.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    for (Eigen::Index c = 0; c < 4; ++c) w.x(r, c) = rows[i][static_cast<std::size_t>(c)];
    w.y[r] = rows[i][4];
  }
  w.samples_used = used;
  return w;
}

// The regression coefficients, then J, m l, C_b, C_w.
std::array<double, 8> parameters(const Eigen::VectorXd& b, double g) {
  const double c = b[3];
  return {b[0], b[1], b[2], c, 1 / c, b[0] / (c * g), b[1] / c, b[2] / c};
}

const char* const kWhat =
    "cubeid fit (a free fall identifies sin phi and phi_dot; torque steps identify the torque and the wheel speed)";
const std::vector<std::string> kColumns = {"sin phi (free fall)", "phi_dot (free fall)", "wheel_speed (torque steps)",
                                           "motor_torque_nm (torque steps)"};

// Standard errors of the 8 parameters by the block jackknife; nullopt if a block cannot be left
// out (the rest no longer separates the coefficients).
std::optional<std::array<double, 8>> jackknife(const Windows& w, double g) {
  const Eigen::Index n = w.y.size();
  std::array<std::array<double, 8>, kJackknifeBlocks> leave_out{};
  for (int q = 0; q < kJackknifeBlocks; ++q) {
    const Eigen::Index lo = n * q / kJackknifeBlocks, hi = n * (q + 1) / kJackknifeBlocks;
    Eigen::MatrixXd x(n - (hi - lo), 4);
    Eigen::VectorXd y(n - (hi - lo));
    x << w.x.topRows(lo), w.x.bottomRows(n - hi);
    y << w.y.head(lo), w.y.tail(n - hi);
    try {
      const Eigen::VectorXd b = offline::fit_least_squares(x, y, kWhat, kColumns).coefficients;
      if (!(b[3] > 0)) return std::nullopt;
      leave_out[static_cast<std::size_t>(q)] = parameters(b, g);
    } catch (const std::invalid_argument&) {
      return std::nullopt;
    }
  }
  std::array<double, 8> se{};
  for (std::size_t p = 0; p < 8; ++p) {
    double mean = 0, sum_sq = 0;
    for (const auto& t : leave_out) mean += t[p] / kJackknifeBlocks;
    for (const auto& t : leave_out) sum_sq += (t[p] - mean) * (t[p] - mean);
    se[p] = std::sqrt(sum_sq * (kJackknifeBlocks - 1) / kJackknifeBlocks);
  }
  return se;
}

}  // namespace

DynamicsFit fit_dynamics(const std::vector<IdSample>& samples, const FitOptions& options) {
  const Windows w = integrate_windows(samples, options);
  DynamicsFit fit;
  fit.windows = static_cast<std::size_t>(w.y.size());
  fit.samples_used = w.samples_used;
  fit.samples_excluded = samples.size() - w.samples_used;
  const auto too_few = [&] {
    return std::invalid_argument(fmt::format(
        "{} windows of {} ms ({} needed; samples on the floor, braked, invalid, without a fresh motor report or not "
        "finite end a window): record the cube off the floor for longer",
        fit.windows, static_cast<double>(options.window_ns) * 1e-6, kMinWindows));
  };
  if (fit.windows < 4) throw too_few();
  // First whether the data separates the coefficients at all (which experiment is missing).
  const offline::LeastSquaresFit ls = offline::fit_least_squares(w.x, w.y, kWhat, kColumns);
  if (fit.windows < kMinWindows) throw too_few();
  const Eigen::VectorXd& b = ls.coefficients;
  if (!(b[3] > 0)) {
    throw std::invalid_argument(fmt::format(
        "cubeid fit: the torque coefficient 1/J came out {:.4g} (expected > 0): the torque column's sign or unit "
        "is wrong, or the torque barely moved phi", b[3]));
  }
  const std::array<double, 8> value = parameters(b, options.g_mps2);
  std::array<double, 8> se{};
  if (const auto jack = jackknife(w, options.g_mps2)) {
    se = *jack;
  } else {  // first-order propagation of the least-squares covariance
    const double c = b[3], g = options.g_mps2;
    const std::array<Eigen::Vector4d, 4> grad = {Eigen::Vector4d{0, 0, 0, -1 / (c * c)},
                                                 Eigen::Vector4d{1 / (c * g), 0, 0, -b[0] / (c * c * g)},
                                                 Eigen::Vector4d{0, 1 / c, 0, -b[1] / (c * c)},
                                                 Eigen::Vector4d{0, 0, 1 / c, -b[2] / (c * c)}};
    for (std::size_t p = 0; p < 4; ++p) se[p] = ls.standard_errors[static_cast<Eigen::Index>(p)];
    for (std::size_t p = 0; p < 4; ++p) se[4 + p] = std::sqrt(std::max(0.0, grad[p].dot(ls.covariance * grad[p])));
  }
  Estimate* const out[8] = {&fit.a_rad_s2,      &fit.b_pivot_per_s,      &fit.b_wheel_per_s,      &fit.c_per_kg_m2,
                            &fit.inertia_kg_m2, &fit.mass_distance_kg_m, &fit.pivot_friction_nm_s, &fit.wheel_friction_nm_s};
  for (std::size_t p = 0; p < 8; ++p) *out[p] = {value[p], se[p]};
  double r0 = 0, r1 = 0;
  for (Eigen::Index i = 0; i < ls.residuals.size(); ++i) {
    r0 += ls.residuals[i] * ls.residuals[i];
    if (i > 0) r1 += ls.residuals[i] * ls.residuals[i - 1];
  }
  fit.residual_lag1_correlation = r0 > 0 ? r1 / r0 : 0.0;
  fit.residual_rms_rad_s = ls.residual_rms;
  fit.delta_phi_dot_rms_rad_s = std::sqrt(w.y.squaredNorm() / static_cast<double>(w.y.size()));
  return fit;
}

}  // namespace cubed::cubeid
