// Device transactions, and how a list of them becomes ioctl(I2C_RDWR) transfers.
//
// A transaction is what the driver means by "read these registers": START, the device address,
// a write (the sub-address; for a register write also the values), then for a read a repeated
// START, the address again and the bytes read; STOP. The LSM9DS0 driver describes each cycle as
// such a list, back to back. How many I2C_RDWR calls the list takes is the adapter's business:
//
//   combined         one I2C_RDWR for the whole list (repeated STARTs between transactions): the
//                    fewest transfers, for adapters that take any message list (i2c-gpio, many
//                    SoC controllers).
//   per_transaction  one I2C_RDWR per transaction: a write, then at most one read, one address,
//                    the form every I2C adapter takes. The Raspberry Pi's need it: i2c-bcm2835
//                    (Pi Zero to 4) refuses a read that is not the last message (-EOPNOTSUPP),
//                    i2c-designware (the Pi 5's RP1) a transfer that changes address (-EINVAL).
//
// choose_plan() decides at start-up by trying the combined form once (hw/i2c_adapter_model.hpp
// has the kernel's rules the fake bus enforces). run() executes a list under that plan in the
// loop: no allocation, no syscall but the bus's transfers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "hw/i2c_bus.hpp"

namespace cubed::hw {

struct I2cTransaction {
  uint16_t addr = 0;                // 7-bit device address
  std::span<const uint8_t> write;   // sub-address [, register values]; never empty
  std::span<uint8_t> read;          // bytes to read after a repeated START; empty = write only
};

enum class I2cTransferPlan : uint8_t { combined, per_transaction };
// What the configuration asks for ([bus] transfer_plan): decide by trying, or one of the two.
enum class I2cPlanRequest : uint8_t { automatic, combined, per_transaction };

const char* to_string(I2cTransferPlan plan) noexcept;  // "combined", "per_transaction"

// One I2C_RDWR call of a run: its bits on the wire (hw/i2c_timing.hpp) and how long the call
// took, CLOCK_MONOTONIC around the ioctl: what the bus meter (hw/bus_meter.hpp) derives the
// SCL rate and the per-transfer cost from.
struct I2cTransferTime {
  uint32_t bits = 0;
  int64_t ns = 0;
};

struct I2cRunResult {
  int error = 0;           // 0, or the failing transfer's -errno (the list stops there)
  std::size_t failed = 0;  // first transaction of the failing transfer (0 under combined: the
                           // kernel does not say which message failed)
  uint32_t transfers = 0;  // I2C_RDWR calls made
};

class I2cSequencer {
 public:
  // Two messages per transaction, within the kernel's 42 per I2C_RDWR.
  static constexpr std::size_t kMaxTransactions = 21;

  explicit I2cSequencer(I2cBus& bus, I2cTransferPlan plan = I2cTransferPlan::per_transaction) noexcept
      : bus_(bus), plan_(plan) {}

  // Start-up, not real-time. automatic: runs `probe` (reads that change nothing in the devices)
  // as one combined transfer and keeps `combined` if the adapter took it, `per_transaction` if
  // it refused the form (-EOPNOTSUPP or -EINVAL: the two Pi drivers' answers). combined: the
  // same trial, and a refusal is the error (the operator asked for a form the adapter cannot
  // do). per_transaction: no trial. Returns 0, or the -errno that decided nothing (a NACK, a
  // bus fault, or the refused forced form).
  int choose_plan(I2cPlanRequest request, std::span<const I2cTransaction> probe) noexcept;
  // The adapter's answer to the combined trial: 0 = took it; the refusal's -errno; or nullopt
  // when no trial ran.
  std::optional<int> trial_result() const noexcept { return trial_; }

  // The transactions in order under the plan; stops at the first failing transfer. Real-time
  // safe: builds the messages in a member array, nothing else.
  I2cRunResult run(std::span<const I2cTransaction> transactions) noexcept;
  // One transaction: one transfer under either plan.
  I2cRunResult run(const I2cTransaction& transaction) noexcept { return run({&transaction, 1}); }

  I2cTransferPlan plan() const noexcept { return plan_; }
  I2cBus& bus() const noexcept { return bus_; }
  // The transfers of the last run() that completed, in order (a failed one is not kept).
  std::span<const I2cTransferTime> last_times() const noexcept { return {times_.data(), timed_}; }

 private:
  std::size_t append(const I2cTransaction& t, std::size_t at) noexcept;
  int timed_transfer(std::size_t messages) noexcept;

  I2cBus& bus_;
  I2cTransferPlan plan_;
  std::optional<int> trial_;
  std::array<I2cMessage, 2 * kMaxTransactions> messages_{};
  std::array<I2cTransferTime, kMaxTransactions> times_{};
  std::size_t timed_ = 0;
};

}  // namespace cubed::hw
