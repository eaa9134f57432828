// Ordinary linear least squares y ≈ X·β with the textbook error estimate: residual variance
// s² = |y − Xβ|²/(n − p) and covariance s²·(XᵀX)⁻¹, so each coefficient comes with its
// standard error. Solved by column-pivoting QR (Eigen), which stays accurate when columns
// differ in scale by orders of magnitude (cubeid's sin φ against a torque in N m).
// Used by cubecal (one line per axis, docs/physics.md §7) and cubeid (the dynamics, §5); the
// only least squares in the project.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace cubed::offline {

struct LeastSquaresFit {
  Eigen::VectorXd coefficients;     // β, one per column of X
  Eigen::VectorXd standard_errors;  // √diag(s²·(XᵀX)⁻¹); 0 when n = p (no degrees of freedom)
  Eigen::MatrixXd covariance;       // s²·(XᵀX)⁻¹
  Eigen::VectorXd residuals;        // y − Xβ
  double residual_rms = 0;          // √(|r|²/n)
  double residual_sigma = 0;        // s = √(|r|²/(n − p))
  int rank = 0;
};

// Throws std::invalid_argument ("<what>: ...") when there are fewer rows than columns or the
// columns are linearly dependent (rank-deficient: the data cannot tell the coefficients apart).
// column_names name the dependent columns in that message.
LeastSquaresFit fit_least_squares(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const std::string& what,
                                  const std::vector<std::string>& column_names);

}  // namespace cubed::offline
