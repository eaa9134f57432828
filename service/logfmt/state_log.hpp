// Estimate and truth logs: one row per edge (keep exactly; other tools read it):
//   t_ns,phi,phi_dot,phi_ddot,theta[,extras]
// t_ns CLOCK_MONOTONIC ns; rad, rad/s, rad/s², rad. The truth log has the same columns
// (cube-sim adds the motor driver's drive columns, drive_columns.hpp). Readers tolerate extra
// columns.
#pragma once

#include <array>
#include <cstdint>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "logfmt/drive_columns.hpp"
#include "logfmt/motion.hpp"

namespace cubed::logfmt {

struct StateRow : Motion {
  double theta = 0.0;  // rad
};

inline constexpr std::array<std::string_view, 5> kStateColumns = {"t_ns", "phi", "phi_dot", "phi_ddot", "theta"};

class StateLogWriter {
 public:
  // Writes the header (the five columns, then extra_columns) at once.
  explicit StateLogWriter(std::ostream& out, std::span<const std::string_view> extra_columns = {});
  // extra: one value per extra column (missing values are written as 0).
  void write(const StateRow& row, std::span<const double> extra = {});

 private:
  std::ostream& out_;
  std::size_t extra_count_;
};

class CsvReader;

class StateLogReader {
 public:
  // source_name: for messages. Checks the header; throws FormatError.
  StateLogReader(std::istream& in, std::string source_name);
  ~StateLogReader();
  // False at end of file; throws FormatError naming file, line and column on a bad row.
  bool next(StateRow& row);
  // The value of extra column `name` in the current row (throws FormatError if the column
  // is absent or malformed).
  double extra(std::string_view name) const;
  // The current row's motor-driver columns (drive_columns.hpp), or nullopt if the log has none.
  std::optional<DriveRow> drive() const;

 private:
  std::unique_ptr<CsvReader> csv_;
  std::string source_;
  std::unique_ptr<DriveColumns> drive_;
};

}  // namespace cubed::logfmt
