#include "validation.hpp"

#include <climits>
#include <string>

#include <cubed/shm/names.hpp>
#include <cubed/shm/segment_error.hpp>

namespace cubed::shm::detail {

void check_segment_name(const std::string& name) {
  if (!valid_name(name))
    throw SegmentError(name, "invalid name (" + std::to_string(name.size()) + " characters): expected " + name_rule() +
                                 ", e.g. " + kDefaultSegmentName);
}

void check_period(const std::string& name, const char* field, int64_t period_ns) {
  if (period_ns < kMinPeriodNs || period_ns > kMaxPeriodNs)
    throw SegmentError(name, std::string(field) + " is " + std::to_string(period_ns) + ", expected " +
                                 std::to_string(kMinPeriodNs) + ".." + std::to_string(kMaxPeriodNs) +
                                 " ns (10 us to an hour)");
}

void check_writer_fields(const std::string& name, int64_t writer_pid, uint64_t generation, int64_t period_ns,
                         uint32_t writer_state) {
  if (writer_pid < 1 || writer_pid > kMaxWriterPid)
    throw SegmentError(name, "writer_pid is " + std::to_string(writer_pid) + ", expected 1.." +
                                 std::to_string(kMaxWriterPid) + " (a Linux pid)");
  if (generation == 0) throw SegmentError(name, "generation is 0, expected a writer's non-zero random value");
  check_period(name, "period_ns", period_ns);
  if (writer_state < static_cast<uint32_t>(WriterState::starting) ||
      writer_state > static_cast<uint32_t>(WriterState::stopped))
    throw SegmentError(name, "writer_state is " + std::to_string(writer_state) +
                                 ", expected 1 (starting), 2 (running) or 3 (stopped)");
}

namespace {
void expect(const std::string& name, const char* field, uint64_t found, uint64_t expected) {
  if (found != expected)
    throw SegmentError(name, std::string(field) + " is " + std::to_string(found) + ", expected " +
                                 std::to_string(expected) +
                                 " (writer and reader built from different cubed versions?)");
}
}  // namespace

void check_header(const std::string& name, const Header& h, uint64_t mapped_size) {
  // The ABI version first: with another version every other field may mean something else.
  if (h.abi_version != kAbiVersion)
    throw SegmentError(name, "ABI version is " + std::to_string(h.abi_version) + ", expected " +
                                 std::to_string(kAbiVersion) +
                                 " (rebuild the client against the running cubed)");
  for_each_layout_field(
      [&](const char* field_name, auto field, uint64_t value) { expect(name, field_name, h.*field, value); });
  expect(name, "segment size", mapped_size, sizeof(Segment));
  check_writer_fields(name, h.writer_pid, h.generation, h.period_ns,
                      h.writer_state.load(std::memory_order_acquire));
}

}  // namespace cubed::shm::detail
