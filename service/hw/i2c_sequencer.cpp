#include "hw/i2c_sequencer.hpp"

#include <cerrno>

#include <cubed/shm/clock.hpp>

#include "hw/i2c_timing.hpp"

namespace cubed::hw {

const char* to_string(I2cTransferPlan plan) noexcept {
  return plan == I2cTransferPlan::combined ? "combined" : "per_transaction";
}

std::size_t I2cSequencer::append(const I2cTransaction& t, std::size_t at) noexcept {
  // i2c_msg.buf is not const, but the kernel only reads a write message's buffer.
  messages_[at++] = I2cMessage{t.addr, 0, static_cast<uint16_t>(t.write.size()), const_cast<uint8_t*>(t.write.data())};
  if (!t.read.empty())
    messages_[at++] = I2cMessage{t.addr, I2cMessage::kRead, static_cast<uint16_t>(t.read.size()), t.read.data()};
  return at;
}

// The transfer of messages_[0, n): two clock reads (vDSO) around the ioctl, nothing else between
// one transfer and the next.
int I2cSequencer::timed_transfer(std::size_t n) noexcept {
  const std::span<I2cMessage> list{messages_.data(), n};
  const int64_t start_ns = shm::monotonic_ns();
  const int error = bus_.transfer(list);
  const int64_t end_ns = shm::monotonic_ns();
  if (error >= 0 && timed_ < times_.size()) {
    const I2cWireCount c = i2c_wire_count(list);
    times_[timed_++] = I2cTransferTime{9 * c.bytes + c.conditions, end_ns - start_ns};
  }
  return error;
}

I2cRunResult I2cSequencer::run(std::span<const I2cTransaction> transactions) noexcept {
  I2cRunResult r;
  timed_ = 0;
  if (plan_ == I2cTransferPlan::combined) {
    if (transactions.empty() || transactions.size() > kMaxTransactions) {
      r.error = -EINVAL;
      return r;
    }
    std::size_t n = 0;
    for (const I2cTransaction& t : transactions) n = append(t, n);
    r.transfers = 1;
    r.error = timed_transfer(n);
    return r;
  }
  for (std::size_t i = 0; i < transactions.size(); ++i) {
    const std::size_t n = append(transactions[i], 0);
    ++r.transfers;
    r.error = timed_transfer(n);
    if (r.error < 0) {
      r.failed = i;
      return r;
    }
  }
  return r;
}

int I2cSequencer::choose_plan(I2cPlanRequest request, std::span<const I2cTransaction> probe) noexcept {
  trial_.reset();
  if (request == I2cPlanRequest::per_transaction) {
    plan_ = I2cTransferPlan::per_transaction;
    return 0;
  }
  plan_ = I2cTransferPlan::combined;
  const int error = run(probe).error;
  trial_ = error;
  if (error == 0) return 0;
  plan_ = I2cTransferPlan::per_transaction;  // whatever follows, never the refused form
  const bool form_refused = error == -EOPNOTSUPP || error == -EINVAL;
  return request == I2cPlanRequest::automatic && form_refused ? 0 : error;
}

}  // namespace cubed::hw
