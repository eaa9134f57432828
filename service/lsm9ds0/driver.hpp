// Lsm9ds0Pair: the two LSM9DS0 chips of the cube, talking only to hw::I2cBus.
//
// Start-up: WHO_AM_I on all four devices; the transfer plan (hw/i2c_sequencer.hpp: the cycle's
// reads in one I2C_RDWR if the adapter takes that, else one per device, as on every Raspberry
// Pi); the config table written, then read back with one auto-increment read per die.
// Each cycle, read_burst(): the burst, back to back with nothing in between: per die a
// transaction that writes the sub-address (STATUS | 0x80, auto-increment) and reads 7 bytes
// (STATUS, OUT_X_L..OUT_Z_H), sensor 1's accelerometer first; plus, every
// reverify_every_cycles, one rotating configuration register (a write of its sub-address and a
// 1-byte read).
//
// Bytes on the wire per cycle (hw/i2c_timing.hpp; 9 bit times a byte, 22.5 µs at 400 kHz):
//   per die   address+W, sub-address | address+R, 7 data           = 2 + 8 = 10 bytes
//   4 dies    40 bytes; combined: 8 STARTs + STOP = 369 bit times = 922.5 µs at 400 kHz
//                       per transaction: 4 × (START, repeated START, STOP) = 372 bits = 930 µs
//   re-verify +4 bytes: +2 conditions (combined) = +95 µs, or +3 in a 5th transfer = +97.5 µs
// Every I2C_RDWR also costs its syscall, the controller's set-up and the completion wake-up
// (the fake bus estimates 50 µs on a Pi 4): 4 per cycle on a Pi, 1 where combined works. The
// README's bus-time table has the totals.
//
// Faults (PX4 / ArduPilot practice): a re-verified register that reads back wrong marks its
// sensor not ok for this cycle, and that die's configuration is rewritten and read back at
// once (extra transfers only in that cycle). A die that stops converting for
// stale_limit_cycles (a reset chip comes back powered down) has its configuration verified at
// once, and rewritten if it was lost. A bus error marks both sensors not ok; the next cycle,
// and then every recovery_interval_cycles, re-probes WHO_AM_I and verifies (rewrites where
// needed) every die before trusting data again. A sensor is ok again only after a burst in
// which both its dies delivered a new conversion, made after any rewrite (a die rewritten by
// the recovery holds conversions from before it: the burst of that cycle does not count).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "hw/i2c_bus.hpp"
#include "hw/i2c_sequencer.hpp"
#include "hw/i2c_timing.hpp"
#include "lsm9ds0/burst_result.hpp"
#include "lsm9ds0/config_table.hpp"
#include "lsm9ds0/counters.hpp"
#include "lsm9ds0/driver_fault.hpp"
#include "lsm9ds0/params.hpp"

namespace cubed::lsm9ds0 {

class Lsm9ds0Pair {
 public:
  // No bus traffic. Throws std::invalid_argument naming the parameter and its valid range.
  Lsm9ds0Pair(hw::I2cBus& bus, const Params& params);
  Lsm9ds0Pair(const Lsm9ds0Pair&) = delete;
  Lsm9ds0Pair& operator=(const Lsm9ds0Pair&) = delete;

  // WHO_AM_I ×4, the transfer plan, configure, verify. Throws std::runtime_error with the
  // operator's message (describe(fault), or why the plan could not be set) on failure.
  void start();

  // The cycle's burst (more transfers only on a fault cycle). Real-time safe: no allocation,
  // no exception, no syscall but the bus's. Call start() first; before it (or after it threw)
  // every sensor reads not ok.
  BurstResult read_burst() noexcept;

  const DriverCounters& counters() const noexcept { return counters_; }
  // The most recent fault (for a deferred log line outside the loop): describe(last_fault(), bus).
  const DriverFault& last_fault() const noexcept { return last_fault_; }
  const char* bus_name() const noexcept { return bus_.name(); }
  const char* adapter_name() const noexcept { return bus_.adapter_name(); }

  // The plan start() chose, and what the adapter answered to the combined trial (nullopt: no
  // trial, the plan was configured).
  hw::I2cTransferPlan transfer_plan() const noexcept { return sequencer_.plan(); }
  std::optional<int> plan_trial_result() const noexcept { return sequencer_.trial_result(); }
  // Transfers of a steady-state cycle without re-verify under the chosen plan: 1 or 4.
  uint32_t transfers_per_cycle() const noexcept {
    return sequencer_.plan() == hw::I2cTransferPlan::combined ? 1 : static_cast<uint32_t>(kDies);
  }
  // One line for the start-up log: adapter, plan, why, and the cycle's transfers.
  std::string describe_plan() const;

  static constexpr std::size_t kDies = 4;  // order in the burst: s1 accel, s1 gyro, s2 accel, s2 gyro
  static constexpr std::size_t kBurstReadBytes = 7;  // STATUS + 3 × 2 output bytes

  // A steady-state cycle's bytes and START/STOPs on the wire under a plan (the header's table):
  // per die address+W, sub-address, address+R and 7 data bytes; one START, one repeated START
  // per die, and one STOP per transfer.
  static constexpr hw::I2cWireCount cycle_wire_count(hw::I2cTransferPlan plan) noexcept {
    const uint32_t dies = static_cast<uint32_t>(kDies);
    const uint32_t bytes = dies * (2 + 1 + static_cast<uint32_t>(kBurstReadBytes));
    return {bytes, plan == hw::I2cTransferPlan::combined ? 2 * dies + 1 : 3 * dies};
  }

 private:
  static constexpr std::size_t kMaxDieEntries = 5;

  uint16_t address(unsigned sensor, Die die) const noexcept;
  int do_run(std::span<const hw::I2cTransaction> transactions) noexcept;
  int do_run(const hw::I2cTransaction& transaction) noexcept { return do_run({&transaction, 1}); }
  DriverFault probe(unsigned sensor, Die die) noexcept;
  DriverFault write_die(unsigned sensor, Die die) noexcept;
  DriverFault verify_die(unsigned sensor, Die die) noexcept;
  // Counts a register that read back `value` against its setting and keeps it as last_fault_.
  DriverFault record_mismatch(unsigned sensor, const RegisterSetting& setting, uint8_t value) noexcept;
  DriverFault configure_die(unsigned sensor, Die die) noexcept;  // write, then verify
  DriverFault recover() noexcept;
  void mark_bus_down() noexcept;
  void rewrite(unsigned sensor, Die die, BurstResult& result) noexcept;
  void retry_pending_rewrites(BurstResult& result) noexcept;
  void decode_into(BurstResult& result) noexcept;
  void check_reverify(BurstResult& result) noexcept;
  void check_frozen(BurstResult& result) noexcept;

  hw::I2cBus& bus_;
  Params params_;
  hw::I2cSequencer sequencer_;
  DriverCounters counters_{};
  DriverFault last_fault_{};

  // The burst, prepared once: each die's transaction, and a slot for the re-verified register.
  std::array<hw::I2cTransaction, kDies + 1> burst_{};
  std::array<uint8_t, kDies> burst_subaddress_{};
  std::array<std::array<uint8_t, kBurstReadBytes>, kDies> burst_data_{};
  uint8_t reverify_subaddress_ = 0;
  uint8_t reverify_value_ = 0;
  unsigned reverify_slot_ = 0;    // rotates over 2 × kConfigEntriesPerSensor registers
  uint32_t reverify_countdown_ = 1;
  // Scratch for start-up / fault transactions (also prepared without allocation).
  std::array<hw::I2cTransaction, kMaxDieEntries> scratch_{};
  std::array<std::array<uint8_t, 2>, kMaxDieEntries> scratch_bytes_{};
  uint8_t block_subaddress_ = 0;
  std::array<uint8_t, kMaxConfigBlockBytes> block_{};

  // Each sensor's small state machine (PX4's ST IMU drivers keep one per device):
  //   unconfigured --configured and verified--> settling --both dies deliver new data--> ok
  //   settling, ok --a register reads back wrong (re-verify, or a frozen die's check)--> rewritten
  //     at once: verified --> settling; not --> rewrite_pending, retried every
  //     recovery_interval_cycles
  //   any --bus error--> unconfigured, both sensors, until recover() verifies every die
  enum class Phase : uint8_t { unconfigured, settling, ok, rewrite_pending };
  struct SensorState {
    Phase phase = Phase::unconfigured;
    Die pending_die = Die::gyro;            // rewrite_pending: the die to write again
    uint32_t rewrite_countdown = 0;         // rewrite_pending: cycles until that attempt
    std::array<uint32_t, 2> stale_run{};    // [die]: cycles without new data
    std::array<bool, 2> frozen_checked{};   // [die]: verified since it froze
    bool rewritten_unread = false;          // a die was rewritten by recover(), no burst since
  };
  std::array<SensorState, 2> sensor_{};
  bool bus_down_ = false;
  uint32_t retry_countdown_ = 0;
  uint32_t cycle_transfers_ = 0;
};

// The header's table: 930 µs (per transaction) and 922.5 µs (combined) at 400 kHz.
static_assert(hw::i2c_wire_time_ns(Lsm9ds0Pair::cycle_wire_count(hw::I2cTransferPlan::per_transaction), 400'000) ==
              930'000);
static_assert(hw::i2c_wire_time_ns(Lsm9ds0Pair::cycle_wire_count(hw::I2cTransferPlan::combined), 400'000) == 922'500);

}  // namespace cubed::lsm9ds0
