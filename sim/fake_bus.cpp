#include "sim/fake_bus.hpp"

#include <algorithm>
#include <cerrno>

#include "hw/i2c_timing.hpp"
#include "hw/linux_i2c_bus.hpp"

namespace cubed::lsm9ds0 {

FakeLsm9ds0Bus::FakeLsm9ds0Bus(SampleSource& source, Clock& clock, const Params& params,
                               FakeBusOptions options) noexcept
    : source_(source),
      clock_(clock),
      options_(options),
      bus_clock_hz_(params.bus_clock_hz),
      scl_hz_(params.bus_clock_hz),
      addresses_{params.sensors[0].gyro_address, params.sensors[0].accel_address,
                 params.sensors[1].gyro_address, params.sensors[1].accel_address},
      dies_{FakeDie(0, Die::gyro), FakeDie(0, Die::accel), FakeDie(1, Die::gyro), FakeDie(1, Die::accel)} {}

void FakeLsm9ds0Bus::set_nack(uint16_t address, bool nack) noexcept {
  std::size_t i = 0;
  while (i < nacked_count_ && nacked_[i] != address) ++i;
  if (nack && i == nacked_count_ && nacked_count_ < nacked_.size()) {
    nacked_[nacked_count_++] = address;
  } else if (!nack && i < nacked_count_) {
    nacked_[i] = nacked_[--nacked_count_];
  }
}

void FakeLsm9ds0Bus::fail_next_transfers(uint32_t n, int error) noexcept {
  fail_remaining_ = n;
  fail_error_ = error;
}

FakeDie* FakeLsm9ds0Bus::find(uint16_t address) noexcept {
  for (std::size_t i = 0; i < nacked_count_; ++i) {
    if (nacked_[i] == address) return nullptr;
  }
  for (std::size_t i = 0; i < addresses_.size(); ++i) {
    if (addresses_[i] == address) return &dies_[i];
  }
  return nullptr;
}

// Messages execute in order; a NACK ends the transfer (earlier messages have happened), with
// the adapter's errno for it. The chip answers as of the moment its message is on the wire.
int FakeLsm9ds0Bus::run_messages(std::span<hw::I2cMessage> messages, int64_t wire_start_ns) noexcept {
  int64_t t_ns = wire_start_ns;
  for (hw::I2cMessage& m : messages) {
    FakeDie* d = find(m.addr);
    if (d == nullptr) return hw::nack_error(options_.adapter);
    if (m.flags & hw::I2cMessage::kRead) {
      d->read({m.buf, m.len}, source_, t_ns);
    } else {
      d->write({m.buf, m.len});
    }
    t_ns += hw::i2c_wire_time_ns(std::span<const hw::I2cMessage>(&m, 1), scl_hz_);
  }
  return 0;
}

std::vector<RecordedTransfer> FakeLsm9ds0Bus::transfers_since(uint64_t first) const {
  std::vector<RecordedTransfer> out;
  const uint64_t oldest = totals_.transfers >= kHistory ? totals_.transfers - kHistory + 1 : 1;
  for (uint64_t n = first < oldest ? oldest : first; n <= totals_.transfers; ++n)
    out.push_back(history_[(n - 1) % kHistory]);
  return out;
}

int FakeLsm9ds0Bus::transfer(std::span<hw::I2cMessage> messages) noexcept {
  ++totals_.transfers;
  RecordedTransfer& record = history_[(totals_.transfers - 1) % kHistory];
  record.number = totals_.transfers;
  record.count = messages.size();
  for (std::size_t i = 0; i < record.kept().size(); ++i) {
    const hw::I2cMessage& m = messages[i];
    record.messages[i] = RecordedMessage{m.addr, m.flags, m.len,
                                         (m.flags & hw::I2cMessage::kRead) == 0 && m.len > 0 ? m.buf[0] : uint8_t{0}};
  }
  const int64_t start_ns = clock_.now_ns();
  if (first_transfer_ns_ < 0) first_transfer_ns_ = start_ns;
  scl_hz_ = static_cast<uint32_t>(static_cast<double>(bus_clock_hz_) *
                                  hw::scl_fraction(options_.core_clock, start_ns - first_transfer_ns_));
  const int64_t wire_start_ns = start_ns + options_.transfer_overhead_ns / 2;

  // What the kernel does with the list, before and instead of the devices.
  const hw::I2cTransferVerdict verdict = hw::judge_transfer(options_.adapter, messages);
  const std::span<hw::I2cMessage> on_wire = messages.first(verdict.messages_run);
  int64_t wire_ns = on_wire.empty() ? 0 : hw::i2c_wire_time_ns(on_wire, scl_hz_);
  int64_t busy_ns = options_.transfer_overhead_ns + wire_ns;
  int result = 0;
  if (verdict.error != 0) {
    ++totals_.refused;
    if (!on_wire.empty()) (void)run_messages(on_wire, wire_start_ns);  // designware: what it queued ran
    result = verdict.error;
  } else if (fail_remaining_ > 0) {
    --fail_remaining_;
    result = -fail_error_;
  } else if (hang_remaining_ > 0) {
    // The controller never completes: the caller waits out the adapter's timeout.
    --hang_remaining_;
    busy_ns = options_.timeout_ns;
    wire_ns = 0;
    result = -ETIMEDOUT;
  } else if (short_remaining_ > 0) {
    // The controller stops part-way and counts what it did; i2c-dev hands that count back.
    --short_remaining_;
    const std::span<hw::I2cMessage> done = messages.first(std::min(short_messages_run_, messages.size()));
    wire_ns = done.empty() ? 0 : hw::i2c_wire_time_ns(done, scl_hz_);
    busy_ns = options_.transfer_overhead_ns + wire_ns;
    const int error = run_messages(done, wire_start_ns);
    result = error < 0 ? error : hw::i2c_rdwr_result(static_cast<long>(done.size()), 0, messages.size());
  } else {
    result = run_messages(messages, wire_start_ns);
  }
  record.result = result;
  totals_.wire_ns += wire_ns;
  totals_.busy_ns += busy_ns;
  if (options_.spend_bus_time) clock_.spend_until(start_ns + busy_ns);
  return result;
}

}  // namespace cubed::lsm9ds0
