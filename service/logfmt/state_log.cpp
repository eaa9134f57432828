#include "logfmt/state_log.hpp"

#include <fmt/format.h>

#include "logfmt/csv_row.hpp"
#include "logfmt/format_error.hpp"

namespace cubed::logfmt {

StateLogWriter::StateLogWriter(std::ostream& out, std::span<const std::string_view> extra_columns)
    : out_(out), extra_count_(extra_columns.size()) {
  std::vector<std::string_view> columns(kStateColumns.begin(), kStateColumns.end());
  columns.insert(columns.end(), extra_columns.begin(), extra_columns.end());
  write_header(out_, columns);
}

void StateLogWriter::write(const StateRow& r, std::span<const double> extra) {
  // {} is fmt's shortest representation that reads back to the same double.
  fmt::memory_buffer line;
  fmt::format_to(std::back_inserter(line), "{},{},{},{},{}", r.t_ns, r.phi, r.phi_dot, r.phi_ddot, r.theta);
  for (std::size_t i = 0; i < extra_count_; ++i) {
    fmt::format_to(std::back_inserter(line), ",{}", i < extra.size() ? extra[i] : 0.0);
  }
  line.push_back('\n');
  out_.write(line.data(), static_cast<std::streamsize>(line.size()));
}

StateLogReader::StateLogReader(std::istream& in, std::string source_name)
    : csv_(std::make_unique<CsvReader>(in, source_name, kStateColumns)),
      source_(std::move(source_name)),
      drive_(std::make_unique<DriveColumns>(*csv_)) {}

StateLogReader::~StateLogReader() = default;

bool StateLogReader::next(StateRow& r) {
  if (!csv_->next()) {
    return false;
  }
  r.t_ns = csv_->integer(0, INT64_MIN, INT64_MAX);
  r.phi = csv_->number(1);
  r.phi_dot = csv_->number(2);
  r.phi_ddot = csv_->number(3);
  r.theta = csv_->number(4);
  return true;
}

double StateLogReader::extra(std::string_view name) const {
  const long column = csv_->column_index(name);
  if (column < 0) {
    throw FormatError(fmt::format("{}: no column '{}' in the header", source_, name));
  }
  return csv_->number(static_cast<std::size_t>(column));
}

std::optional<DriveRow> StateLogReader::drive() const { return drive_->read(*csv_); }

}  // namespace cubed::logfmt
