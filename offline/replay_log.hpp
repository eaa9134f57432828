// A whole raw log (logfmt/raw_log.hpp) replayed into an estimate log (logfmt/state_log.hpp,
// extra column `status`: the shm::StatusBit bits the service would have published), row by row
// through replay_sample, with each row's drive columns (when the log has them) as the model
// mode's inputs (replay/drive_input.hpp). Deterministic: the same log and parameters give
// byte-identical output; baseline and fused ignore the drive columns, so their output is the same
// with or without them.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>

#include "estimator/calibration.hpp"
#include "estimator/params.hpp"

namespace cubed::replay {

struct ReplaySummary {
  uint64_t rows = 0;         // samples replayed
  uint64_t valid = 0;        // of them published with kValid
  bool had_fresh_flags = false;  // the log carried s1_a_fresh..s2_g_fresh (else: all fresh)
  bool had_drive = false;        // the log carried wheel_speed and motor_torque_nm
  uint64_t drive_valid = 0;      // rows whose drive was a valid model input (fresh)
};

// raw_name: the log's file name for error messages. Throws logfmt::FormatError (file, line,
// column) on a malformed log and std::invalid_argument on unusable params / calibration.
ReplaySummary replay_log(std::istream& raw, const std::string& raw_name, std::ostream& estimate,
                         const estimator::Params& params, const estimator::Calibration& calibration);

}  // namespace cubed::replay
