#include "lsm9ds0/driver.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "lsm9ds0/decode.hpp"
#include "lsm9ds0/registers.hpp"

namespace cubed::lsm9ds0 {
namespace {

// Both dies have WHO_AM_I, and STATUS followed by OUT_X_L .. OUT_Z_H, at the same sub-addresses
// (registers.hpp), so one burst layout and one identity read serve either die.
constexpr uint8_t kWhoAmIRegister = reg(GyroRegister::WHO_AM_I_G);
constexpr uint8_t kStatusRegister = reg(GyroRegister::STATUS_REG_G);
static_assert(kWhoAmIRegister == reg(AccelRegister::WHO_AM_I_XM));
static_assert(kStatusRegister == reg(AccelRegister::STATUS_REG_A));
static_assert(reg(GyroRegister::OUT_X_L_G) == kStatusRegister + 1 && reg(AccelRegister::OUT_X_L_A) == kStatusRegister + 1);

constexpr unsigned burst_sensor(std::size_t slot) { return static_cast<unsigned>(slot / 2); }
// Each sensor's accelerometer first: sensor 1's is the data-ready die, read nearest the edge.
constexpr Die burst_die(std::size_t slot) { return slot % 2 == 0 ? Die::accel : Die::gyro; }

void check_range(const char* key, uint64_t value, uint64_t lo, uint64_t hi) {
  if (value < lo || value > hi) {
    throw std::invalid_argument(fmt::format("lsm9ds0.{} = {}: expected {}..{}", key, value, lo, hi));
  }
}

bool is_nack(int error) { return error == -ENXIO || error == -EREMOTEIO; }

// Every setting owns bits that must read 0, so all ones fails every one of them.
constexpr uint8_t kMatchesNoSetting = 0xFF;
constexpr bool matches_no_setting(uint8_t value) {
  for (unsigned s = 0; s < 2; ++s)
    for (const RegisterSetting& e : config_table(s))
      if (matches(e, value)) return false;
  return true;
}
static_assert(matches_no_setting(kMatchesNoSetting));

}  // namespace

Lsm9ds0Pair::Lsm9ds0Pair(hw::I2cBus& bus, const Params& params)
    : bus_(bus), params_(params), sequencer_(bus) {
  std::array<uint16_t, 4> seen{};
  for (unsigned s = 0; s < 2; ++s) {
    for (Die die : {Die::gyro, Die::accel}) {
      const uint16_t a = address(s, die);
      const char* key = die == Die::gyro ? "gyro_address" : "accel_address";
      if (!hw::is_device_address(a)) {
        throw std::invalid_argument(
            fmt::format("lsm9ds0 sensor {} {} = {:#04x}: expected a 7-bit address 0x08..0x77", s + 1, key, a));
      }
      for (unsigned i = 0; i < s * 2 + static_cast<unsigned>(die); ++i) {
        if (seen[i] == a) {
          throw std::invalid_argument(fmt::format(
              "lsm9ds0 sensor {} {} = {:#04x}: address already used by another die", s + 1, key, a));
        }
      }
      seen[s * 2 + static_cast<unsigned>(die)] = a;
    }
  }
  for_each_param(params_, [](const char* key, uint32_t value, int64_t lo, int64_t hi, const char*) {
    check_range(key, value, static_cast<uint64_t>(lo), static_cast<uint64_t>(hi));
  });

  for (std::size_t d = 0; d < kDies; ++d) {
    burst_subaddress_[d] = kStatusRegister | kAutoIncrement;
    burst_[d] = hw::I2cTransaction{address(burst_sensor(d), burst_die(d)), {&burst_subaddress_[d], 1},
                                   burst_data_[d]};
  }
  burst_[kDies] = hw::I2cTransaction{0, {&reverify_subaddress_, 1}, {&reverify_value_, 1}};
}

uint16_t Lsm9ds0Pair::address(unsigned sensor, Die die) const noexcept {
  const SensorParams& p = params_.sensors[sensor];
  return die == Die::gyro ? p.gyro_address : p.accel_address;
}

// A failure is charged to the die whose transaction failed (every transaction addresses one
// die); the burst under the combined plan is one transfer for all four dies, and then the
// kernel does not say which (DriverFault::combined).
int Lsm9ds0Pair::do_run(std::span<const hw::I2cTransaction> transactions) noexcept {
  const hw::I2cRunResult r = sequencer_.run(transactions);
  cycle_transfers_ += r.transfers;
  counters_.transfers += r.transfers;
  if (r.error >= 0) return 0;
  ++counters_.bus_errors;
  if (is_nack(r.error)) ++counters_.nacks;
  const uint16_t failed = transactions[r.failed].addr;
  unsigned sensor = 0;
  Die die = Die::gyro;
  for (unsigned s = 0; s < 2; ++s) {
    for (Die d : {Die::gyro, Die::accel}) {
      if (address(s, d) == failed) std::tie(sensor, die) = std::pair{s, d};
    }
  }
  const bool combined = transactions.data() == burst_.data() && sequencer_.plan() == hw::I2cTransferPlan::combined;
  last_fault_ = DriverFault::failed_transfer(sensor, die, failed, r.error, combined);
  return r.error;
}

DriverFault Lsm9ds0Pair::probe(unsigned sensor, Die die) noexcept {
  const uint16_t a = address(sensor, die);
  scratch_bytes_[0][0] = kWhoAmIRegister;
  scratch_bytes_[0][1] = 0;
  if (do_run(hw::I2cTransaction{a, {&scratch_bytes_[0][0], 1}, {&scratch_bytes_[0][1], 1}}) < 0)
    return last_fault_;
  const uint8_t expected = die == Die::gyro ? kGyroWhoAmI : kAccelWhoAmI;
  if (scratch_bytes_[0][1] != expected) {
    ++counters_.whoami_errors;
    last_fault_ = DriverFault::wrong_register(DriverFault::Kind::whoami, sensor, die, a, kWhoAmIRegister, "WHO_AM_I",
                                              scratch_bytes_[0][1], expected);
    return last_fault_;
  }
  return {};
}

DriverFault Lsm9ds0Pair::write_die(unsigned sensor, Die die) noexcept {
  const uint16_t a = address(sensor, die);
  std::size_t n = 0;
  for (const RegisterSetting& s : config_table(sensor)) {
    if (s.die != die) continue;
    // Plain sub-address (no 0x80): one register per write transaction (the table's registers
    // are not all adjacent).
    scratch_bytes_[n] = {s.reg, value_to_write(s)};
    scratch_[n] = hw::I2cTransaction{a, scratch_bytes_[n], {}};
    ++n;
  }
  if (do_run({scratch_.data(), n}) < 0) return last_fault_;
  return {};
}

DriverFault Lsm9ds0Pair::verify_die(unsigned sensor, Die die) noexcept {
  const uint16_t a = address(sensor, die);
  // The whole block in one auto-increment read: one transfer with a single read.
  const RegisterBlock block = config_block(sensor, die);
  block_subaddress_ = block.first | kAutoIncrement;
  // Never another die's block left from before (both gyros are set alike): zeros read as a
  // powered-down CTRL_REG1, which fails the check.
  block_.fill(0);
  if (do_run(hw::I2cTransaction{a, {&block_subaddress_, 1}, {block_.data(), block.count}}) < 0)
    return last_fault_;
  for (const RegisterSetting& s : config_table(sensor)) {
    if (s.die != die) continue;
    const uint8_t value = block_[s.reg - block.first];
    if (!matches(s, value)) return record_mismatch(sensor, s, value);
  }
  return {};
}

DriverFault Lsm9ds0Pair::record_mismatch(unsigned sensor, const RegisterSetting& s, uint8_t value) noexcept {
  ++counters_.register_mismatches;
  last_fault_ = DriverFault::wrong_register(DriverFault::Kind::mismatch, sensor, s.die, address(sensor, s.die), s.reg,
                                            s.name, value, s.set_bits, s.set_bits | s.clear_bits);
  return last_fault_;
}

DriverFault Lsm9ds0Pair::configure_die(unsigned sensor, Die die) noexcept {
  if (DriverFault f = write_die(sensor, die)) return f;
  return verify_die(sensor, die);
}

void Lsm9ds0Pair::start() {
  for (unsigned s = 0; s < 2; ++s) {
    for (Die die : {Die::gyro, Die::accel}) {
      if (DriverFault f = probe(s, die)) throw std::runtime_error(describe(f, bus_.name()));
    }
  }
  // The plan: the cycle's own reads as the trial (they change nothing in the chips).
  const int plan_error = sequencer_.choose_plan(params_.transfer_plan, {burst_.data(), kDies});
  if (sequencer_.trial_result()) counters_.transfers += 1;
  if (plan_error != 0) {
    const bool refused = params_.transfer_plan == hw::I2cPlanRequest::combined &&
                         (plan_error == -EOPNOTSUPP || plan_error == -EINVAL);
    throw std::runtime_error(
        refused ? fmt::format("{} ({}): [bus] transfer_plan = \"combined\": the adapter refused the burst as one "
                              "transfer: {} (errno {}); expected \"auto\" or \"per_transaction\" for this adapter",
                              bus_.name(), bus_.adapter_name(), std::strerror(-plan_error), -plan_error)
                : fmt::format("{} ({}): the trial of the combined burst failed: {} (errno {}); check wiring and "
                              "`i2cdetect`",
                              bus_.name(), bus_.adapter_name(), std::strerror(-plan_error), -plan_error));
  }
  for (unsigned s = 0; s < 2; ++s) {
    for (Die die : {Die::gyro, Die::accel}) {
      if (DriverFault f = configure_die(s, die)) throw std::runtime_error(describe(f, bus_.name()));
    }
    sensor_[s] = SensorState{Phase::settling};
  }
  bus_down_ = false;
  reverify_countdown_ = params_.reverify_every_cycles;
}

std::string Lsm9ds0Pair::describe_plan() const {
  const std::optional<int> trial = sequencer_.trial_result();
  const std::string why = !trial        ? std::string("as configured")
                          : *trial == 0 ? std::string("the adapter took the burst as one transfer")
                                        : fmt::format("the adapter refused the burst as one transfer: {} (errno {})",
                                                      std::strerror(-*trial), -*trial);
  const uint32_t n = transfers_per_cycle();
  return fmt::format("I2C adapter '{}' on {}: transfer plan {} ({}), {} transfer{} per cycle", bus_.adapter_name(),
                     bus_.name(), hw::to_string(sequencer_.plan()), why, n, n == 1 ? "" : "s");
}

DriverFault Lsm9ds0Pair::recover() noexcept {
  for (unsigned s = 0; s < 2; ++s) {
    for (Die die : {Die::gyro, Die::accel}) {
      if (DriverFault f = probe(s, die)) return f;
    }
  }
  for (unsigned s = 0; s < 2; ++s) {
    bool rewritten = false;
    for (Die die : {Die::gyro, Die::accel}) {
      DriverFault f = verify_die(s, die);
      if (f.kind == DriverFault::Kind::mismatch) {  // e.g. the chip lost power: rewrite
        ++counters_.reconfigurations;
        rewritten = true;
        f = configure_die(s, die);
      }
      if (f) return f;
    }
    sensor_[s] = SensorState{Phase::settling};
    sensor_[s].rewritten_unread = rewritten;
  }
  return {};
}

void Lsm9ds0Pair::mark_bus_down() noexcept {
  if (!bus_down_) retry_countdown_ = 0;  // first attempt on the next cycle
  bus_down_ = true;
  // The recovery verifies (and rewrites) every die: no rewrite stays pending.
  for (SensorState& state : sensor_) state.phase = Phase::unconfigured;
}

BurstResult Lsm9ds0Pair::read_burst() noexcept {
  BurstResult result;
  cycle_transfers_ = 0;

  if (bus_down_) {
    if (retry_countdown_ > 0) {
      --retry_countdown_;
      result.error = last_fault_.kind == DriverFault::Kind::bus_error ? last_fault_.error : -EIO;
      return result;  // rate-limited: no bus traffic this cycle
    }
    result.reconfigured = true;
    if (const DriverFault f = recover()) {
      retry_countdown_ = params_.recovery_interval_cycles - 1;
      for (SensorState& state : sensor_) state.phase = Phase::unconfigured;
      result.error = f.kind == DriverFault::Kind::bus_error ? f.error : -EIO;
      result.transfers = cycle_transfers_;
      return result;
    }
    bus_down_ = false;
  }

  // The burst of the cycle.
  bool reverify = false;
  if (--reverify_countdown_ == 0) {
    reverify_countdown_ = params_.reverify_every_cycles;
    reverify = true;
    const unsigned s = reverify_slot_ / kConfigEntriesPerSensor;
    const RegisterSetting& e = config_table(s)[reverify_slot_ % kConfigEntriesPerSensor];
    reverify_subaddress_ = e.reg;
    burst_[kDies].addr = address(s, e.die);
  }
  // The buffers are the last cycle's until the bus writes them: a read that did not happen
  // must not pass for a new conversion, so each STATUS starts as "no new data", and the
  // re-verified register as a value no setting accepts.
  for (auto& bytes : burst_data_) bytes[0] = 0;
  reverify_value_ = kMatchesNoSetting;
  const std::size_t n = kDies + (reverify ? 1 : 0);
  const int r = do_run({burst_.data(), n});
  if (r >= 0) {
    const std::span<const hw::I2cTransferTime> times = sequencer_.last_times();
    result.timed_transfers = std::min(times.size(), result.transfer_times.size());
    std::copy_n(times.begin(), result.timed_transfers, result.transfer_times.begin());
  }
  if (r < 0) {
    // Whichever device failed, the recovery probes each before data are trusted again.
    result.error = r;
    mark_bus_down();
  } else {
    decode_into(result);
    // A die rewritten by this cycle's recovery still holds conversions made before the
    // rewrite, new to the host (it read nothing while the bus was down): not yet this
    // configuration's data. The next burst's are.
    for (unsigned s = 0; s < 2; ++s) {
      if (!sensor_[s].rewritten_unread) continue;
      sensor_[s].rewritten_unread = false;
      sensor_[s].phase = Phase::settling;
      result.sensor[s].ok = false;
    }
    if (reverify) check_reverify(result);
    check_frozen(result);
    retry_pending_rewrites(result);
  }
  result.transfers = cycle_transfers_;
  return result;
}

void Lsm9ds0Pair::decode_into(BurstResult& result) noexcept {
  std::array<std::array<bool, 2>, 2> fresh{};  // [sensor][die]
  for (std::size_t d = 0; d < kDies; ++d) {
    const unsigned s = burst_sensor(d);
    const Die die = burst_die(d);
    const auto& bytes = burst_data_[d];
    const DieStatus st = decode_status(bytes[0]);
    const std::array<int16_t, 3> raw = decode_xyz(&bytes[1]);
    SensorSample& out = result.sensor[s];
    for (int k = 0; k < 3; ++k) {
      if (die == Die::accel) {
        out.raw_accel[k] = raw[k];
        out.accel_mps2[k] = accel_mps2_from_raw(raw[k]);
      } else {
        out.raw_gyro[k] = raw[k];
        out.gyro_rad_s[k] = gyro_rad_s_from_raw(raw[k]);
      }
    }
    (die == Die::accel ? out.accel_fresh : out.gyro_fresh) = st.fresh;
    (die == Die::accel ? out.accel_overrun : out.gyro_overrun) = st.overrun;
    const bool die_saturated = is_saturated(raw);
    (die == Die::accel ? out.accel_saturated : out.gyro_saturated) = die_saturated;
    out.saturated = out.saturated || die_saturated;
    const auto di = static_cast<std::size_t>(die);
    fresh[s][di] = st.fresh;
    SensorState& state = sensor_[s];
    if (st.fresh) {
      state.stale_run[di] = 0;
      state.frozen_checked[di] = false;
    } else {
      ++counters_.stale_samples;
      if (state.stale_run[di] < params_.stale_limit_cycles) ++state.stale_run[di];
    }
    if (st.overrun && !overrun_expected(s, die)) ++counters_.overrun_samples;
  }
  for (unsigned s = 0; s < 2; ++s) {
    SensorState& state = sensor_[s];
    if (state.phase == Phase::settling && fresh[s][0] && fresh[s][1]) state.phase = Phase::ok;
    const bool frozen = state.stale_run[0] >= params_.stale_limit_cycles ||
                        state.stale_run[1] >= params_.stale_limit_cycles;
    result.sensor[s].ok = state.phase == Phase::ok && !frozen;
  }
}

void Lsm9ds0Pair::check_frozen(BurstResult& result) noexcept {
  // A die that stops converting has most likely been reset (brown-out, ESD): its CTRL_REG1
  // comes back powered down. Verify its whole configuration once, as soon as it counts as
  // frozen, rather than waiting for the rotation (reverify_every_cycles may be slow).
  for (unsigned s = 0; s < 2 && !bus_down_; ++s) {
    for (Die die : {Die::gyro, Die::accel}) {
      const auto di = static_cast<std::size_t>(die);
      SensorState& state = sensor_[s];
      if (state.stale_run[di] < params_.stale_limit_cycles || state.frozen_checked[di]) continue;
      state.frozen_checked[di] = true;
      const DriverFault f = verify_die(s, die);
      if (f.kind == DriverFault::Kind::bus_error) {
        result.error = f.error;
        mark_bus_down();
        return;
      }
      if (f.kind != DriverFault::Kind::mismatch) continue;  // configured right: truly frozen
      result.register_mismatch = true;
      result.sensor[s].ok = false;
      if (state.phase != Phase::rewrite_pending) rewrite(s, die, result);
    }
  }
}

void Lsm9ds0Pair::check_reverify(BurstResult& result) noexcept {
  const unsigned s = reverify_slot_ / kConfigEntriesPerSensor;
  const RegisterSetting& e = config_table(s)[reverify_slot_ % kConfigEntriesPerSensor];
  reverify_slot_ = (reverify_slot_ + 1) % (2 * kConfigEntriesPerSensor);
  if (matches(e, reverify_value_)) return;

  (void)record_mismatch(s, e, reverify_value_);
  result.register_mismatch = true;
  result.sensor[s].ok = false;  // this cycle's data came from the misconfigured die

  // Rewrite that die now: extra transfers only on this fault cycle (unless a rewrite that
  // did not verify is already pending: its own rate-limited retry handles it).
  if (sensor_[s].phase != Phase::rewrite_pending) rewrite(s, e.die, result);
}

void Lsm9ds0Pair::rewrite(unsigned s, Die die, BurstResult& result) noexcept {
  ++counters_.reconfigurations;
  result.reconfigured = true;
  sensor_[s].phase = Phase::unconfigured;
  const DriverFault g = configure_die(s, die);
  if (!g) {
    sensor_[s].phase = Phase::settling;  // ok again once both dies deliver conversions made after the rewrite
    return;
  }
  if (g.kind == DriverFault::Kind::bus_error) {
    result.error = g.error;
    mark_bus_down();
    return;
  }
  // The register did not take the value: try again later, rate-limited.
  sensor_[s].phase = Phase::rewrite_pending;
  sensor_[s].pending_die = die;
  sensor_[s].rewrite_countdown = params_.recovery_interval_cycles;
}

void Lsm9ds0Pair::retry_pending_rewrites(BurstResult& result) noexcept {
  for (unsigned s = 0; s < 2 && !bus_down_; ++s) {
    SensorState& state = sensor_[s];
    if (state.phase != Phase::rewrite_pending) continue;
    if (state.rewrite_countdown > 0) {
      --state.rewrite_countdown;
      continue;
    }
    rewrite(s, state.pending_die, result);
  }
}

}  // namespace cubed::lsm9ds0
