// The register configuration of both LSM9DS0 chips, as one table per sensor of
// {die, register, set_bits, clear_bits}: written at start-up, read back to verify, and
// re-checked one entry per cycle in the loop (PX4's _register_cfg / RegisterCheck pattern, e.g.
// src/drivers/imu/st/lsm9ds1/LSM9DS1.hpp).
//
// Rates (the gyro has no 200 Hz rate: CTRL_REG1_G offers 95, 190, 380 and 760 Hz; every die runs
// on its own clock, docs/estimator.md "Sample timing"):
//   sensor 1 accel  200 Hz  its DRDY on INT1_XM *is* the 5 ms loop clock, so the burst that
//                           follows the edge always reads a conversion that is ~0 old (plus the
//                           wake-up latency and <1 ms of bus time); at exactly one conversion
//                           per cycle, ZYXOR here means a cycle was missed.
//   sensor 2 accel  400 Hz  free-running against sensor 1's clock: 2 conversions per cycle, so
//                           every cycle sees a fresh one; worst-case age one period, 2.5 ms,
//                           plus clock tolerance (we allow 10 %: ≤ 2.75 ms). ZYXOR is expected.
//   both gyros      380 Hz  1.9 conversions per cycle, every cycle fresh; worst-case age
//                           2.63 ms (+10 %: ≤ 2.9 ms). ZYXOR is expected.
// With 190 Hz gyros or a 200 Hz sensor-2 accelerometer a drifting clock would leave some
// cycles without a fresh sample; the faster rates cost nothing on the bus (we read once).
//
// Filters: both accelerometers use the same anti-alias bandwidth (194 Hz) so that their
// dynamic terms keep the same phase and cancel in s1 − μ·s2 (docs/physics.md §3); 194 Hz sits at
// the 400 Hz die's Nyquist frequency. Gyro bandwidth 100 Hz (the widest at 380 Hz): the
// balancing controller wants the least phase lag; 100 Hz is the loop's Nyquist frequency.
// High-pass filters and FIFOs off, full scales ±2 g / ±245 dps (best resolution: the cube's
// accelerations stay well below 2 g; saturation is flagged by decode.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "lsm9ds0/registers.hpp"

namespace cubed::lsm9ds0 {

struct RegisterSetting {
  Die die;
  uint8_t reg;
  uint8_t set_bits;    // must read 1
  uint8_t clear_bits;  // must read 0; bits in neither mask are not ours (reserved, unused)
  const char* name;    // for error messages
};

constexpr uint8_t reg(GyroRegister r) noexcept { return static_cast<uint8_t>(r); }
constexpr uint8_t reg(AccelRegister r) noexcept { return static_cast<uint8_t>(r); }

namespace detail {

// Both chips get the same entries except the accelerometer rate and the INT1_XM routing.
// (CTRL_REG2_G, the gyro high-pass set-up, is left out: HPen = 0 makes it irrelevant.)
constexpr std::array<RegisterSetting, 9> make_table(uint8_t accel_aodr, bool drdy_on_int1) {
  using namespace ctrl1_g;
  const uint8_t ctrl1_g_value = DR_380HZ | BW_380HZ_100HZ | PD | ZEN | XEN | YEN;
  const uint8_t ctrl1_xm_value =
      accel_aodr | ctrl1_xm::BDU | ctrl1_xm::AZEN | ctrl1_xm::AYEN | ctrl1_xm::AXEN;
  const uint8_t int1 = drdy_on_int1 ? ctrl3_xm::P1_DRDYA : 0;
  return {{
      {Die::gyro, reg(GyroRegister::CTRL_REG1_G), ctrl1_g_value,
       static_cast<uint8_t>(~ctrl1_g_value), "CTRL_REG1_G"},
      {Die::gyro, reg(GyroRegister::CTRL_REG3_G), 0, 0xFF, "CTRL_REG3_G"},  // DRDY_G unused
      {Die::gyro, reg(GyroRegister::CTRL_REG4_G), ctrl4_g::BDU,
       ctrl4_g::BLE | ctrl4_g::FS_MASK | ctrl4_g::ST_MASK, "CTRL_REG4_G"},
      {Die::gyro, reg(GyroRegister::CTRL_REG5_G), 0,
       ctrl5_g::BOOT | ctrl5_g::FIFO_EN | ctrl5_g::HPEN | ctrl5_g::OUT_SEL_MASK, "CTRL_REG5_G"},
      {Die::accel, reg(AccelRegister::INT_CTRL_REG_M), int_ctrl_m::IEA,
       int_ctrl_m::PP_OD | int_ctrl_m::IEL, "INT_CTRL_REG_M"},
      {Die::accel, reg(AccelRegister::CTRL_REG0_XM), 0, ctrl0_xm::FIFO_EN | ctrl0_xm::WTM_EN,
       "CTRL_REG0_XM"},
      {Die::accel, reg(AccelRegister::CTRL_REG1_XM), ctrl1_xm_value,
       static_cast<uint8_t>(~ctrl1_xm_value), "CTRL_REG1_XM"},
      {Die::accel, reg(AccelRegister::CTRL_REG2_XM), ctrl2_xm::ABW_194HZ,
       static_cast<uint8_t>((ctrl2_xm::ABW_MASK & ~ctrl2_xm::ABW_194HZ) | ctrl2_xm::AFS_MASK |
                            ctrl2_xm::AST_MASK),
       "CTRL_REG2_XM"},
      {Die::accel, reg(AccelRegister::CTRL_REG3_XM), int1, static_cast<uint8_t>(~int1),
       "CTRL_REG3_XM"},
  }};
}

inline constexpr auto kSensor1Table = make_table(ctrl1_xm::AODR_200HZ, true);
inline constexpr auto kSensor2Table = make_table(ctrl1_xm::AODR_400HZ, false);

}  // namespace detail

inline constexpr std::size_t kConfigEntriesPerSensor = detail::kSensor1Table.size();

// sensor: 0 (its accelerometer clocks the loop) or 1.
constexpr std::span<const RegisterSetting> config_table(unsigned sensor) noexcept {
  return sensor == 0 ? std::span<const RegisterSetting>(detail::kSensor1Table)
                     : std::span<const RegisterSetting>(detail::kSensor2Table);
}

// A die's configuration registers as one contiguous block, read back with one auto-increment
// read (one transfer with a single read: what every I²C adapter takes). Gyro: CTRL_REG1_G ..
// CTRL_REG5_G, 0x20-0x24, 5 bytes. Accel/mag: INT_CTRL_REG_M .. CTRL_REG3_XM, 0x12-0x22,
// 17 bytes; the registers between them hold the magnetometer's interrupt source, thresholds,
// offsets and references, unused here and harmless to read.
struct RegisterBlock {
  uint8_t first = 0;
  uint8_t count = 0;
};

constexpr RegisterBlock config_block(unsigned sensor, Die die) noexcept {
  uint8_t lo = 0xFF, hi = 0;
  for (const RegisterSetting& s : config_table(sensor)) {
    if (s.die != die) continue;
    lo = s.reg < lo ? s.reg : lo;
    hi = s.reg > hi ? s.reg : hi;
  }
  return RegisterBlock{lo, static_cast<uint8_t>(hi - lo + 1)};
}

inline constexpr std::size_t kMaxConfigBlockBytes = 17;
static_assert(config_block(0, Die::gyro).first == 0x20 && config_block(0, Die::gyro).count == 5);
static_assert(config_block(0, Die::accel).first == 0x12 && config_block(0, Die::accel).count == kMaxConfigBlockBytes);
static_assert(config_block(1, Die::accel).count == config_block(0, Die::accel).count);

// The value to write: the bits we own, with every bit outside both masks left at 0 (all such
// bits are 0 after reset, so writing 0 there keeps the reset meaning).
constexpr uint8_t value_to_write(const RegisterSetting& s) noexcept { return s.set_bits; }

constexpr bool matches(const RegisterSetting& s, uint8_t value) noexcept {
  return (value & s.set_bits) == s.set_bits && (value & s.clear_bits) == 0;
}

// How old a die's newest conversion is at the edge, from the rates above (the estimator's
// measurement model, estimator/sample_timing.hpp): sensor 1's accelerometer converts at the edge
// itself (age 0); a free-running die's newest conversion lies anywhere in the last period of its
// own clock, so its age is uniform in [0, 1/ODR): mean half a period, width one period. The
// burst reads within a millisecond of the edge, so a conversion can also fall after the edge;
// that shifts the range by the read latency (≈ 0.1–0.5 ms on a Pi), which is left out here.
struct SampleTiming {
  double age_s = 0;     // expected age at the edge
  double spread_s = 0;  // width of the uniform range the age lies in (0: known)
};

constexpr double configured_odr_hz(unsigned sensor, Die die) noexcept {
  for (const RegisterSetting& s : config_table(sensor)) {
    if (die == Die::gyro && s.die == Die::gyro && s.reg == reg(GyroRegister::CTRL_REG1_G)) return gyro_odr_hz(s.set_bits);
    if (die == Die::accel && s.die == Die::accel && s.reg == reg(AccelRegister::CTRL_REG1_XM)) return accel_odr_hz(s.set_bits);
  }
  return 0.0;
}

constexpr SampleTiming sample_timing(unsigned sensor, Die die) noexcept {
  if (sensor == 0 && die == Die::accel) return {};
  const double period_s = 1.0 / configured_odr_hz(sensor, die);
  return {0.5 * period_s, period_s};
}
static_assert(configured_odr_hz(0, Die::accel) == 200.0 && configured_odr_hz(1, Die::accel) == 400.0);
static_assert(configured_odr_hz(0, Die::gyro) == 380.0 && configured_odr_hz(1, Die::gyro) == 380.0);

// Overruns are by design on dies that convert faster than the loop reads; only where a die
// converts once per cycle does ZYXOR mean a lost sample (counted as overrun_samples).
constexpr bool overrun_expected(unsigned sensor, Die die) noexcept {
  return !(sensor == 0 && die == Die::accel);
}

}  // namespace cubed::lsm9ds0
