// The raw log: one row per data-ready edge, the int16 register values exactly as read from
// the chips (chip axes, before any sign flip or calibration). Other tools read this format;
// keep it exactly:
//   t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,s2_ay,s2_az,s2_gx,s2_gy,s2_gz[,extras]
// t_ns: the edge's CLOCK_MONOTONIC time, ns. The writer may add the extras
// s1_a_fresh,s1_g_fresh,s2_a_fresh,s2_g_fresh (1 = the die had a new conversion since the
// previous edge, 0 = its registers still held the previous one); the reader tolerates any
// extras and reads these four when present, and the motor driver's drive columns
// (drive_columns.hpp) when present.
#pragma once

#include <array>
#include <cstdint>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "logfmt/drive_columns.hpp"

namespace cubed::logfmt {

struct RawRow {
  int64_t t_ns = 0;
  // [sensor 0/1][x, y, z]
  std::array<std::array<int16_t, 3>, 2> accel{};
  std::array<std::array<int16_t, 3>, 2> gyro{};
  // [sensor][0 = accel, 1 = gyro]
  std::array<std::array<bool, 2>, 2> fresh{};
  bool has_fresh = false;  // the file carried the fresh columns
  // The motor driver's report (drive_columns.hpp), when the file carries it (cubestat
  // --record, cube-sim); the replay hands it to the model-based estimator mode.
  std::optional<DriveRow> drive;
};

inline constexpr std::array<std::string_view, 13> kRawColumns = {
    "t_ns",  "s1_ax", "s1_ay", "s1_az", "s1_gx", "s1_gy", "s1_gz",
    "s2_ax", "s2_ay", "s2_az", "s2_gx", "s2_gy", "s2_gz"};
inline constexpr std::array<std::string_view, 4> kRawFreshColumns = {"s1_a_fresh", "s1_g_fresh", "s2_a_fresh",
                                                                      "s2_g_fresh"};

class RawLogWriter {
 public:
  // Writes the header at once.
  explicit RawLogWriter(std::ostream& out, bool with_fresh_flags = true);
  void write(const RawRow& row);

 private:
  std::ostream& out_;
  bool with_fresh_;
};

class CsvReader;

class RawLogReader {
 public:
  // source_name: for messages. Checks the header; throws FormatError.
  RawLogReader(std::istream& in, std::string source_name);
  ~RawLogReader();
  // False at end of file; throws FormatError naming file, line and column on a bad row.
  bool next(RawRow& row);
  // The value of extra column `name` in the current row (e.g. cubestat --record's phi):
  // throws FormatError naming the file if the column is absent, or file:line:column if the
  // value is malformed.
  [[nodiscard]] double extra(std::string_view name) const;
  [[nodiscard]] bool has_column(std::string_view name) const noexcept;

 private:
  std::unique_ptr<CsvReader> csv_;
  std::array<long, 4> fresh_column_{};
  bool has_fresh_ = false;
  DriveColumns drive_;
  std::string source_;
};

}  // namespace cubed::logfmt
