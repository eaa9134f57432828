#include "offline/replay_log.hpp"

#include <cubed/shm/layout.hpp>

#include "estimator/estimator.hpp"
#include "logfmt/raw_log.hpp"
#include "logfmt/state_log.hpp"
#include "offline/drive_input.hpp"
#include "offline/replay_sample.hpp"

namespace cubed::replay {

ReplaySummary replay_log(std::istream& raw, const std::string& raw_name, std::ostream& estimate,
                         const estimator::Params& params, const estimator::Calibration& calibration) {
  estimator::Estimator estimator(params, calibration);
  logfmt::RawLogReader reader(raw, raw_name);
  static constexpr std::string_view kExtra[] = {"status"};
  logfmt::StateLogWriter writer(estimate, kExtra);

  ReplaySummary summary;
  logfmt::RawRow row;
  while (reader.next(row)) {
    pipeline::RawRegisters registers;
    pipeline::RawFreshness flags;
    registers_from_row(row, registers, flags);
    const pipeline::Drive drive = drive_from_row(row.drive);
    const ReplayedSample out = replay_sample(estimator, registers, flags, row.t_ns, drive);
    const double extra[] = {static_cast<double>(out.status)};
    writer.write({row.t_ns, out.estimate.phi, out.estimate.phi_dot, out.estimate.phi_ddot, out.estimate.theta}, extra);
    ++summary.rows;
    if (out.status & shm::kValid) ++summary.valid;
    summary.had_fresh_flags = row.has_fresh;
    summary.had_drive = row.drive.has_value();
    if (pipeline::drive_input(drive).valid) ++summary.drive_valid;
  }
  return summary;
}

}  // namespace cubed::replay
