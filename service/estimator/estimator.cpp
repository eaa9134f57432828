#include "estimator/estimator.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <variant>

namespace cubed::estimator {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

ModeRun make_mode(const Params& params) {
  switch (params.mode) {
    case Mode::baseline: return ModeRun(std::in_place_type<BaselineRun>, params);
    case Mode::model: return ModeRun(std::in_place_type<ModelRun>, params);
    case Mode::fused: break;
  }
  return ModeRun(std::in_place_type<FusedRun>, params);
}

}  // namespace

Estimator::Estimator(const Params& params, const Calibration& calibration)
    : params_(params), measure_(params, calibration), mode_(make_mode(params)) {
  // Every key's range, the model's included (param_table.hpp), as the loader checks it.
  if (std::string e = check(params); !e.empty()) throw std::invalid_argument(e);
  if (std::string e = check(calibration); !e.empty()) throw std::invalid_argument("calibration." + e);
}

Output Estimator::update(const Input& in, const DriveInput& drive) noexcept {
  Output out;
  out.gravity_ratio = out.phi_acc = out.phi_ddot_tan = out.phi_dot_gyro = nan;
  Measurement m = measure_.measure(in, last_motion_, last_gyro_bias_rad_s_, out);
  Cycle cycle{.drive = drive};
  cycle.dt_s = advance_clock(in.edge_time_ns, cycle.restart, m, out);
  std::visit([&](auto& mode) noexcept { mode.run(m, cycle, out); }, mode_);
  last_motion_.phi_dot = std::fabs(out.phi_dot);
  last_motion_.phi_ddot = std::fabs(out.phi_ddot);
  last_motion_.phi_dddot = std::fabs(std::visit([](const auto& mode) noexcept { return mode.jerk_rad_s3(); }, mode_));
  last_gyro_bias_rad_s_ = out.gyro_bias_rad_s;
  return out;
}

// Time since the last edge (int64 ns: never 32-bit time arithmetic). Returns dt.
double Estimator::advance_clock(int64_t edge_time_ns, bool& restart, Measurement& m, Output& out) noexcept {
  double dt_s = params_.nominal_period_s;
  if (have_edge_) {
    const int64_t dt_ns = edge_time_ns - last_edge_ns_;
    if (dt_ns <= 0) {
      // Not monotonic: this sample's time is wrong, keep the last good edge as reference.
      m.bad = true;
      out.status |= status::implausible;
    } else {
      dt_s = static_cast<double>(dt_ns) * 1e-9;
      if (dt_s > params_.max_gap_s) restart = true;
      last_edge_ns_ = edge_time_ns;
    }
  } else {
    have_edge_ = true;
    last_edge_ns_ = edge_time_ns;
  }
  return dt_s;
}

}  // namespace cubed::estimator
