#include "offline/least_squares.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace cubed::offline {

LeastSquaresFit fit_least_squares(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const std::string& what,
                                  const std::vector<std::string>& column_names) {
  const Eigen::Index n = X.rows();
  const Eigen::Index p = X.cols();
  if (y.size() != n) throw std::invalid_argument(fmt::format("{}: {} rows but {} targets", what, n, y.size()));
  if (n < p) throw std::invalid_argument(fmt::format("{}: {} data points cannot fit {} coefficients", what, n, p));

  // Scale columns to unit norm before the rank decision, so a small-valued column (a torque
  // in N m next to sin φ) is not taken for a dependent one.
  Eigen::VectorXd norms = X.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < p; ++j) {
    if (!(norms[j] > 0)) {
      const std::string name = j < static_cast<Eigen::Index>(column_names.size()) ? column_names[j] : "?";
      throw std::invalid_argument(fmt::format("{}: the column '{}' is zero throughout: the data do not exercise it",
                                              what, name));
    }
  }
  const Eigen::MatrixXd Xs = X * norms.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Xs);
  qr.setThreshold(1e-9);
  if (qr.rank() < p) {
    std::string names;
    for (const auto& name : column_names) names += (names.empty() ? "" : ", ") + name;
    throw std::invalid_argument(fmt::format(
        "{}: the data cannot separate the coefficients ({}): rank {} of {}; record data that vary them independently",
        what, names, qr.rank(), p));
  }
  LeastSquaresFit fit;
  fit.rank = static_cast<int>(qr.rank());
  const Eigen::VectorXd beta_scaled = qr.solve(y);
  fit.coefficients = beta_scaled.cwiseQuotient(norms);
  fit.residuals = y - X * fit.coefficients;
  const double sse = fit.residuals.squaredNorm();
  fit.residual_rms = std::sqrt(sse / static_cast<double>(n));
  const Eigen::Index dof = n - p;
  fit.residual_sigma = dof > 0 ? std::sqrt(sse / static_cast<double>(dof)) : 0.0;
  // (XᵀX)⁻¹ = D⁻¹ (XsᵀXs)⁻¹ D⁻¹ with D = diag(norms); XsᵀXs is well conditioned after scaling.
  const Eigen::MatrixXd inv_scaled = (Xs.transpose() * Xs).inverse();
  const Eigen::MatrixXd inv = norms.cwiseInverse().asDiagonal() * inv_scaled * norms.cwiseInverse().asDiagonal();
  fit.covariance = fit.residual_sigma * fit.residual_sigma * inv;
  fit.standard_errors = fit.covariance.diagonal().cwiseSqrt();
  return fit;
}

}  // namespace cubed::offline
