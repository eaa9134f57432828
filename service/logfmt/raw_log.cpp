#include "logfmt/raw_log.hpp"

#include <fmt/format.h>

#include "logfmt/csv_row.hpp"
#include "logfmt/format_error.hpp"

namespace cubed::logfmt {

RawLogWriter::RawLogWriter(std::ostream& out, bool with_fresh_flags) : out_(out), with_fresh_(with_fresh_flags) {
  if (with_fresh_) {
    out_ << fmt::format("{},{}\n", fmt::join(kRawColumns, ","), fmt::join(kRawFreshColumns, ","));
  } else {
    write_header(out_, kRawColumns);
  }
}

void RawLogWriter::write(const RawRow& r) {
  fmt::memory_buffer line;
  fmt::format_to(std::back_inserter(line), "{}", r.t_ns);
  for (unsigned s = 0; s < 2; ++s) {
    fmt::format_to(std::back_inserter(line), ",{},{},{},{},{},{}", r.accel[s][0], r.accel[s][1], r.accel[s][2], r.gyro[s][0],
                   r.gyro[s][1], r.gyro[s][2]);
  }
  if (with_fresh_) {
    fmt::format_to(std::back_inserter(line), ",{:d},{:d},{:d},{:d}", r.fresh[0][0], r.fresh[0][1], r.fresh[1][0], r.fresh[1][1]);
  }
  line.push_back('\n');
  out_.write(line.data(), static_cast<std::streamsize>(line.size()));
}

RawLogReader::RawLogReader(std::istream& in, std::string source_name)
    : csv_(std::make_unique<CsvReader>(in, source_name, kRawColumns)), drive_(*csv_), source_(std::move(source_name)) {
  has_fresh_ = true;
  for (unsigned i = 0; i < 4; ++i) {
    fresh_column_[i] = csv_->column_index(kRawFreshColumns[i]);
    has_fresh_ = has_fresh_ && fresh_column_[i] >= 0;
  }
}

RawLogReader::~RawLogReader() = default;

bool RawLogReader::next(RawRow& r) {
  if (!csv_->next()) {
    return false;
  }
  r.t_ns = csv_->integer(0, INT64_MIN, INT64_MAX);
  for (unsigned s = 0; s < 2; ++s) {
    for (unsigned a = 0; a < 3; ++a) {
      r.accel[s][a] = static_cast<int16_t>(csv_->integer(1 + 6 * s + a, -32768, 32767));
      r.gyro[s][a] = static_cast<int16_t>(csv_->integer(4 + 6 * s + a, -32768, 32767));
    }
  }
  r.has_fresh = has_fresh_;
  r.fresh = {};
  if (has_fresh_) {
    for (unsigned i = 0; i < 4; ++i) {
      r.fresh[i / 2][i % 2] = csv_->integer(static_cast<std::size_t>(fresh_column_[i]), 0, 1) == 1;
    }
  }
  r.drive = drive_.read(*csv_);
  return true;
}

bool RawLogReader::has_column(std::string_view name) const noexcept { return csv_->column_index(name) >= 0; }

double RawLogReader::extra(std::string_view name) const {
  const long column = csv_->column_index(name);
  if (column < 0) throw FormatError(fmt::format("{}: no column '{}' in the header", source_, name));
  return csv_->number(static_cast<std::size_t>(column));
}

}  // namespace cubed::logfmt
