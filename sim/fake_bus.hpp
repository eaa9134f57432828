// FakeLsm9ds0Bus: the I²C bus with both LSM9DS0 chips on it, modelled at register level, so
// the production driver runs against it unchanged (hw::I2cBus). Conversions come from a
// SampleSource (the cube simulator), timed by a Clock at the ODR the die's registers select.
// The bus sits behind a model of the cube's I²C adapter driver (hw/i2c_adapter_model.hpp): a
// transfer the Raspberry Pi's i2c-bcm2835 or i2c-designware would refuse fails here with the
// errno they return, and a NACK has the errno they give it.
// Fault injection covers what the cube has shown or may show: a missing device (NACK), bus
// faults (EIO), a hung controller (the adapter's timeout, then -ETIMEDOUT), a controller that
// ends a transfer part-way and says only how many messages it did, a brown-out of one
// register, a frozen output, a wrong chip.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "hw/i2c_adapter_model.hpp"
#include "hw/i2c_bus.hpp"
#include "lsm9ds0/clock.hpp"
#include "sim/fake_die.hpp"
#include "lsm9ds0/params.hpp"
#include "sim/sample_source.hpp"

namespace cubed::lsm9ds0 {

struct FakeBusOptions {
  // Spend the time the transfer takes on a real bus (busy-wait on a real clock, advance a
  // virtual one), so loop timings in tests are realistic. Default on.
  bool spend_bus_time = true;
  // Whose rules the transfers obey: the Pi 4's controller unless a test says otherwise.
  hw::I2cAdapterModel adapter = hw::I2cAdapterModel::bcm2835;
  // What one ioctl(I2C_RDWR) costs beyond its bits on the wire: the syscall, i2c-dev's copies,
  // the controller's set-up, and the wake-up of the caller by the controller's completion
  // interrupt. An estimate for a Raspberry Pi 4 (README "The bus plan"); half is spent before
  // the START, half after the STOP.
  int64_t transfer_overhead_ns = 50'000;
  // The adapter's timeout (I2C_TIMEOUT): what a hung transfer costs before -ETIMEDOUT.
  int64_t timeout_ns = 10'000'000;
  // SCL below the configured rate, as a Pi's scaled core clock makes it (hw/i2c_adapter_model.hpp).
  hw::CoreClockScaling core_clock = hw::CoreClockScaling::none;
};

// What the fake saw of one message (tests assert the burst's shape).
struct RecordedMessage {
  uint16_t addr = 0;
  uint16_t flags = 0;
  uint16_t len = 0;
  uint8_t first_byte = 0;  // write messages: the sub-address
};

// One ioctl(I2C_RDWR) as the fake saw it: its first messages and what it returned.
struct RecordedTransfer {
  static constexpr std::size_t kMessages = 12;  // the burst under the combined plan has 10
  uint64_t number = 0;       // 1, 2, ... in the order of the calls
  int result = 0;            // 0 or -errno
  std::size_t count = 0;     // messages in the call (only the first kMessages are kept)
  std::array<RecordedMessage, kMessages> messages{};
  std::span<const RecordedMessage> kept() const noexcept { return {messages.data(), count < kMessages ? count : kMessages}; }
};

// Totals since construction, for tests and figures.
struct FakeBusTotals {
  uint64_t transfers = 0;  // ioctl(I2C_RDWR) calls, refused ones included
  uint64_t refused = 0;    // ... that the adapter's rules refused (hw::judge_transfer)
  int64_t wire_ns = 0;     // time on the wire (bits at bus_clock_hz)
  int64_t busy_ns = 0;     // wire time plus the per-transfer overhead (and hung timeouts)
};

class FakeLsm9ds0Bus final : public hw::I2cBus {
 public:
  // The chips answer at params.sensors[i] addresses; params.bus_clock_hz sets the bus time.
  FakeLsm9ds0Bus(SampleSource& source, Clock& clock, const Params& params = {},
                 FakeBusOptions options = {}) noexcept;

  int transfer(std::span<hw::I2cMessage> messages) noexcept override;
  const char* name() const noexcept override { return "fake"; }
  // The emulated kernel adapter's name, e.g. "bcm2835 (i2c@7e804000)".
  const char* adapter_name() const noexcept override { return hw::kernel_adapter_name(options_.adapter); }

  // --- Fault injection.
  void set_nack(uint16_t address, bool nack) noexcept;
  // The next n transfers fail with -error before touching any device.
  void fail_next_transfers(uint32_t n, int error = 5 /* EIO */) noexcept;
  // The next n transfers hang until the adapter's timeout and fail with -ETIMEDOUT.
  void hang_next_transfers(uint32_t n) noexcept { hang_remaining_ = n; }
  // The next n transfers end after their first `messages_run` messages, and the controller
  // answers with that count, as an adapter driver that stops part-way does; the call returns
  // what the Linux bus makes of such an answer (hw::i2c_rdwr_result). The later messages never
  // reach the devices, and their read buffers keep whatever the caller left in them.
  void short_next_transfers(uint32_t n, std::size_t messages_run) noexcept {
    short_remaining_ = n;
    short_messages_run_ = messages_run;
  }
  FakeDie& die(unsigned sensor, Die die) noexcept { return dies_[index(sensor, die)]; }

  // --- Observation.
  const FakeBusTotals& totals() const noexcept { return totals_; }
  uint64_t transfers() const noexcept { return totals_.transfers; }
  // The calls numbered `first` and later, oldest first (the last kHistory calls are kept).
  // For tests; allocates.
  std::vector<RecordedTransfer> transfers_since(uint64_t first) const;
  static constexpr std::size_t kHistory = 32;
  const FakeBusOptions& options() const noexcept { return options_; }

 private:
  static constexpr std::size_t index(unsigned sensor, Die die) noexcept {
    return sensor * 2 + static_cast<std::size_t>(die);
  }
  FakeDie* find(uint16_t address) noexcept;
  int run_messages(std::span<hw::I2cMessage> messages, int64_t wire_start_ns) noexcept;

  SampleSource& source_;
  Clock& clock_;
  FakeBusOptions options_;
  uint32_t bus_clock_hz_;   // the configured SCL rate
  uint32_t scl_hz_;         // the rate the current transfer runs at (core_clock)
  int64_t first_transfer_ns_ = -1;
  std::array<uint16_t, 4> addresses_;
  std::array<FakeDie, 4> dies_;
  std::array<uint16_t, 8> nacked_{};
  std::size_t nacked_count_ = 0;
  uint32_t fail_remaining_ = 0;
  int fail_error_ = 5;
  uint32_t hang_remaining_ = 0;
  uint32_t short_remaining_ = 0;
  std::size_t short_messages_run_ = 0;
  FakeBusTotals totals_{};
  std::array<RecordedTransfer, kHistory> history_{};
};

}  // namespace cubed::lsm9ds0
