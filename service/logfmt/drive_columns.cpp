#include "logfmt/drive_columns.hpp"

#include <fmt/format.h>

#include "logfmt/csv_row.hpp"

namespace cubed::logfmt {

std::string format_drive(const DriveRow& d) {
  return fmt::format(",{},{},{:d},{:d}", d.wheel_speed_rad_s, d.motor_torque_nm, d.brake, d.fresh);
}

DriveColumns::DriveColumns(const CsvReader& csv) noexcept
    : wheel_speed_(csv.column_index(kDriveColumns[0])),
      torque_(csv.column_index(kDriveColumns[1])),
      brake_(csv.column_index(kDriveColumns[2])),
      fresh_(csv.column_index(kDriveColumns[3])) {}

std::optional<DriveRow> DriveColumns::read(const CsvReader& csv) const {
  if (!present()) return std::nullopt;
  DriveRow d;
  d.wheel_speed_rad_s = csv.number(static_cast<std::size_t>(wheel_speed_));
  d.motor_torque_nm = csv.number(static_cast<std::size_t>(torque_));
  d.brake = brake_ >= 0 && csv.integer(static_cast<std::size_t>(brake_), 0, 1) == 1;
  d.fresh = fresh_ < 0 || csv.integer(static_cast<std::size_t>(fresh_), 0, 1) == 1;
  return d;
}

}  // namespace cubed::logfmt
