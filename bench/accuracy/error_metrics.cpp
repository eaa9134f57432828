#include "error_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cubed::accuracy {
namespace {

// RMS of estimate[i] − truth[i − lag] over valid i (and valid i − lag).
double rms_at(const std::vector<double>& e, const std::vector<double>& t, const std::vector<bool>& valid, int lag) {
  double sum = 0;
  std::size_t n = 0;
  const auto size = static_cast<long>(std::min(e.size(), t.size()));
  for (long i = 0; i < size; ++i) {
    const long j = i - lag;
    if (j < 0 || j >= size || !valid[static_cast<std::size_t>(i)] || !valid[static_cast<std::size_t>(j)]) continue;
    const double d = e[static_cast<std::size_t>(i)] - t[static_cast<std::size_t>(j)];
    sum += d * d;
    ++n;
  }
  return n == 0 ? std::numeric_limits<double>::quiet_NaN() : std::sqrt(sum / static_cast<double>(n));
}

}  // namespace

ErrorFigures error_figures(const std::vector<double>& estimate, const std::vector<double>& truth,
                           const std::vector<bool>& valid, int max_lag) {
  ErrorFigures f;
  double sum = 0;
  for (std::size_t i = 0; i < std::min(estimate.size(), truth.size()); ++i) {
    if (!valid[i]) continue;
    const double d = estimate[i] - truth[i];
    sum += d * d;
    f.max_abs = std::max(f.max_abs, std::fabs(d));
    ++f.count;
  }
  if (f.count == 0) {
    f.rms = f.max_abs = f.lag_samples = std::numeric_limits<double>::quiet_NaN();
    return f;
  }
  f.rms = std::sqrt(sum / static_cast<double>(f.count));

  double truth_sum = 0, truth_sq = 0;
  for (std::size_t i = 0; i < std::min(estimate.size(), truth.size()); ++i) {
    if (valid[i]) truth_sum += truth[i], truth_sq += truth[i] * truth[i];
  }
  const double n = static_cast<double>(f.count);
  const double truth_spread = std::sqrt(std::max(0.0, truth_sq / n - (truth_sum / n) * (truth_sum / n)));
  if (!(truth_spread > f.rms)) {
    f.lag_samples = std::numeric_limits<double>::quiet_NaN();
    return f;
  }

  std::vector<double> r;
  for (int lag = -max_lag; lag <= max_lag; ++lag) r.push_back(rms_at(estimate, truth, valid, lag));
  std::size_t best = 0;
  for (std::size_t k = 1; k < r.size(); ++k) {
    if (std::isfinite(r[k]) && (!std::isfinite(r[best]) || r[k] < r[best])) best = k;
  }
  f.lag_samples = static_cast<double>(best) - max_lag;
  if (best > 0 && best + 1 < r.size()) {
    // Vertex of the parabola through the squared RMS (quadratic in a small shift for smooth
    // signals) at best − 1, best, best + 1.
    const double a = r[best - 1] * r[best - 1], b = r[best] * r[best], c = r[best + 1] * r[best + 1];
    const double denom = a - 2 * b + c;
    if (denom > 0) f.lag_samples += 0.5 * (a - c) / denom;
  }
  return f;
}

}  // namespace cubed::accuracy

namespace cubed::accuracy {

std::vector<bool> transient_mask(const std::vector<double>& t_s, const std::vector<double>& phi_dot,
                                 const std::vector<double>& phi_ddot, double after_s) {
  std::vector<bool> mask(t_s.size(), false);
  double until = -1;
  for (std::size_t i = 1; i < t_s.size(); ++i) {
    const double dt = t_s[i] - t_s[i - 1];
    const double smooth = std::max(std::fabs(phi_ddot[i]), std::fabs(phi_ddot[i - 1])) * dt;
    // 0.02 rad/s ≈ 1.1 °/s: above the plant's smooth change, below the smallest tap seen.
    if (std::fabs(phi_dot[i] - phi_dot[i - 1]) > 2.0 * smooth + 0.02) until = t_s[i] + after_s;
    // The edge before the step too: its estimate may already see the new conversions.
    if (t_s[i] <= until) mask[i] = mask[i - 1] = true;
  }
  return mask;
}

}  // namespace cubed::accuracy

namespace cubed::accuracy {

Validity validity(const std::vector<bool>& valid, const std::vector<bool>& counted) {
  Validity v;
  std::size_t run = 0;
  for (std::size_t i = 0; i < valid.size() && i < counted.size(); ++i) {
    if (!counted[i]) continue;
    ++v.counted;
    if (valid[i]) {
      run = 0;
      continue;
    }
    ++v.invalid;
    v.longest_run = std::max(v.longest_run, ++run);
  }
  return v;
}

}  // namespace cubed::accuracy
