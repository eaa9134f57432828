// The motor driver's report (shm::MotorReport, as cubed publishes it in each State) as extra
// columns of a log. cubestat --record, cube-sim's raw and truth logs and cubeid all spell them so:
//   wheel_speed      rad/s, the wheel relative to the body (ψ̇, docs/physics.md §5: the report's φ̇_w)
//   motor_torque_nm  N m, T_M the driver applied over the interval that ended at this row
//   brake            1 = the wheel brake was engaged (the body equation does not hold)
//   drive_fresh      1 = the report was fresh at this row (0: the values are the last known)
// A log carries the drive when it has wheel_speed and motor_torque_nm; brake (default 0) and
// drive_fresh (default 1) are optional, so older truth logs still read.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace cubed::logfmt {

struct DriveRow {
  double wheel_speed_rad_s = 0.0;
  double motor_torque_nm = 0.0;
  bool brake = false;
  bool fresh = false;
};

inline constexpr std::array<std::string_view, 4> kDriveColumns = {"wheel_speed", "motor_torque_nm", "brake",
                                                                  "drive_fresh"};

// ",w,t,b,f" in the column order above, shortest round-trip decimals (appended to a row).
std::string format_drive(const DriveRow& d);

class CsvReader;

// Where a log's drive columns are, found once from its header.
class DriveColumns {
 public:
  explicit DriveColumns(const CsvReader& csv) noexcept;
  [[nodiscard]] bool present() const noexcept { return wheel_speed_ >= 0 && torque_ >= 0; }
  // The current row's drive, or nullopt if the log has none. Throws FormatError (file, line,
  // column) on a malformed value; brake and drive_fresh must be 0 or 1.
  [[nodiscard]] std::optional<DriveRow> read(const CsvReader& csv) const;

 private:
  long wheel_speed_, torque_, brake_, fresh_;
};

}  // namespace cubed::logfmt
