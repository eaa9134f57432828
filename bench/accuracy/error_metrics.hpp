// How far an estimate is from the truth: RMS and max error over the samples the estimator
// marked valid, and the delay (lag) that minimises the RMS error, the way a controller would
// feel it. Both series are sampled at the same edges.
#pragma once

#include <cstddef>
#include <vector>

namespace cubed::accuracy {

struct ErrorFigures {
  double rms = 0;          // same unit as the inputs
  double max_abs = 0;
  double lag_samples = 0;  // > 0: the estimate follows the truth this many samples late; NaN
                           // when the truth hardly moves (its spread below the RMS error):
                           // there is no delay to see, only noise
  std::size_t count = 0;   // samples compared
};

// valid[i]: sample i counts. The lag is searched over ±max_lag whole samples, then refined by a
// parabola through the RMS at the best lag and its neighbours (sub-sample resolution); samples
// whose shifted partner is outside the record or invalid are left out at that lag.
ErrorFigures error_figures(const std::vector<double>& estimate, const std::vector<double>& truth,
                           const std::vector<bool>& valid, int max_lag = 10);

}  // namespace cubed::accuracy

namespace cubed::accuracy {

// The samples within `after_s` of an impulsive event in the truth: a tap or a floor impact shows
// as a step of phi_dot between two edges far larger than phi_ddot·dt explains. Used to report
// the error outside those transients separately.
std::vector<bool> transient_mask(const std::vector<double>& t_s, const std::vector<double>& phi_dot,
                                 const std::vector<double>& phi_ddot, double after_s);

}  // namespace cubed::accuracy

namespace cubed::accuracy {

// How often, and for how long at a stretch, the estimator withheld validity among the samples
// that count (after the warm-up): what a controller that must ride through invalid samples sees.
struct Validity {
  std::size_t counted = 0;       // samples considered
  std::size_t invalid = 0;       // of them not valid
  std::size_t longest_run = 0;   // most consecutive invalid samples
};
Validity validity(const std::vector<bool>& valid, const std::vector<bool>& counted);

}  // namespace cubed::accuracy
