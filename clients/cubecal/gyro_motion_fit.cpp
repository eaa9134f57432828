#include "gyro_motion_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "estimator/two_accel_geometry.hpp"
#include "offline/least_squares.hpp"
#include "lsm9ds0/decode.hpp"

namespace cubed::cubecal {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kMinRangeDeg = 5.0;
// Only the ratio |G|/(|1 − mu|·g) matters here, and the calibrated accelerometers are within
// a fraction of a percent of g_n at rest.
constexpr double kG = 9.80665;
constexpr double kGravityTolerance = 0.05;
// A gyro that follows the angle leaves residuals of a fraction of the swing; one that does not
// (wrong die, dead axis) leaves about the swing itself.
constexpr double kMaxResidualFraction = 0.2;

}  // namespace

GyroMotionFit fit_gyro_motion(const std::vector<estimator::Input>& samples, const estimator::Calibration& calibration,
                              double mu, const std::array<double, 2>& rest_rad_s, const std::string& source) {
  if (samples.size() < 10) throw std::invalid_argument(fmt::format("{}: too few samples for the motion fit", source));
  const auto n = static_cast<Eigen::Index>(samples.size());
  Eigen::VectorXd phi(n);
  std::array<Eigen::VectorXd, 2> integral{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  std::vector<bool> use(samples.size());
  std::array<double, 2> acc{0, 0};
  double lo = 1e300, hi = -1e300;
  for (Eigen::Index i = 0; i < n; ++i) {
    const estimator::Input& in = samples[static_cast<std::size_t>(i)];
    if (!in.sensor[0].ok || !in.sensor[1].ok) {
      throw std::invalid_argument(fmt::format("{}: sample {} has a failed transfer", source, i + 1));
    }
    for (std::size_t s = 0; s < 2; ++s) {
      if (std::fabs(in.sensor[s].gyro_rad_s[2]) >= lsm9ds0::kSaturationRaw * lsm9ds0::kGyroRadSPerLsb) {
        throw std::invalid_argument(fmt::format(
            "{}: sensor{} gyro z saturated at sample {} (faster than the +-245 dps range): the integral is lost; "
            "rock the cube more slowly", source, s + 1, i + 1));
      }
    }
    const estimator::Vec3 f1 = estimator::apply(calibration.sensor[0].accel, in.sensor[0].accel_mps2);
    const estimator::Vec3 f2 = estimator::apply(calibration.sensor[1].accel, in.sensor[1].accel_mps2);
    const estimator::Vec3 G = estimator::geometry::gravity_difference(f1, f2, mu);
    phi[i] = estimator::geometry::phi_from_g(G, mu);
    // Rows where the accelerometer angle cannot be trusted (a clipped axis, an impact on the
    // floor that breaks |G| = |1 − mu|·g, docs/physics.md §3) stay out of the regression; the
    // gyro integral still runs through them.
    use[i] = !in.sensor[0].saturated && !in.sensor[1].saturated &&
             estimator::geometry::gravity_plausible(estimator::geometry::gravity_ratio(G, mu, kG), kGravityTolerance);
    if (use[i]) {
      lo = std::min(lo, phi[i]);
      hi = std::max(hi, phi[i]);
    }
    if (i > 0) {
      // The rate read at edge i is the gyro's newest conversion, on average half a gyro period
      // (≈ 1.3 ms at 380 Hz) old: the best value for the interval (t_{i−1}, t_i] that ends
      // there. Taking the previous edge's value instead lags a whole period more, which on an
      // exponential fall (λ ≈ 10/s) reads the scale ~8 % high. int64 ns difference first.
      const double dt_s = static_cast<double>(in.edge_time_ns - samples[static_cast<std::size_t>(i - 1)].edge_time_ns) * 1e-9;
      for (std::size_t s = 0; s < 2; ++s) acc[s] += (in.sensor[s].gyro_rad_s[2] - rest_rad_s[s]) * dt_s;
    }
    integral[0][i] = acc[0];
    integral[1][i] = acc[1];
  }
  GyroMotionFit fit;
  fit.phi_range_deg = (hi - lo) * kRadToDeg;
  fit.duration_s = static_cast<double>(samples.back().edge_time_ns - samples.front().edge_time_ns) * 1e-9;
  if (fit.phi_range_deg < kMinRangeDeg) {
    throw std::invalid_argument(fmt::format(
        "{}: the cube moved only {:.2f} deg; rock it by hand through at least {:.0f} deg for the gyro fit", source,
        fit.phi_range_deg, kMinRangeDeg));
  }
  Eigen::Index rows = 0;
  for (bool u : use) rows += u ? 1 : 0;
  Eigen::VectorXd y(rows);
  std::array<Eigen::VectorXd, 2> x{Eigen::VectorXd(rows), Eigen::VectorXd(rows)};
  for (Eigen::Index i = 0, r = 0; i < n; ++i) {
    if (!use[static_cast<std::size_t>(i)]) continue;
    y[r] = phi[i];
    x[0][r] = integral[0][i];
    x[1][r] = integral[1][i];
    ++r;
  }
  for (std::size_t s = 0; s < 2; ++s) {
    Eigen::MatrixXd X(rows, 2);
    X.col(0) = x[s];
    X.col(1).setOnes();
    const std::string what = fmt::format("{}: sensor{} gyro z motion fit", source, s + 1);
    const offline::LeastSquaresFit ls = offline::fit_least_squares(X, y, what, {"integrated gyro z", "offset"});
    const double sign_scale = -ls.coefficients[0];
    fit.sign[s] = sign_scale < 0 ? -1.0 : 1.0;
    fit.scale[s] = std::fabs(sign_scale);
    fit.scale_se[s] = ls.standard_errors[0];
    fit.residual_rms_deg[s] = ls.residual_rms * kRadToDeg;
    if (fit.residual_rms_deg[s] > kMaxResidualFraction * fit.phi_range_deg) {
      throw std::invalid_argument(fmt::format(
          "{}: sensor{} gyro z does not follow the accelerometer angle (residual {:.2f} deg over a {:.2f} deg "
          "swing): wrong axis or a dead gyro", source, s + 1, fit.residual_rms_deg[s], fit.phi_range_deg));
    }
  }
  return fit;
}

void apply_gyro_motion(const GyroMotionFit& fit, const std::array<double, 2>& rest_rad_s,
                       estimator::Calibration& calibration) {
  for (std::size_t s = 0; s < 2; ++s) {
    estimator::AxisCalibration& z = calibration.sensor[s].gyro.axis[2];
    z = {fit.sign[s], fit.scale[s], -fit.sign[s] * fit.scale[s] * rest_rad_s[s]};
  }
}

}  // namespace cubed::cubecal
