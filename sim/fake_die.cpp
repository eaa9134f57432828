#include "sim/fake_die.hpp"

#include "lsm9ds0/config_table.hpp"
#include "lsm9ds0/registers.hpp"

namespace cubed::lsm9ds0 {
namespace {

constexpr uint8_t kStatus = 0x27;  // STATUS_REG_G / STATUS_REG_A
constexpr uint8_t kOutFirst = 0x28;
constexpr uint8_t kOutLast = 0x2D;

}  // namespace

FakeDie::FakeDie(unsigned sensor, Die die) noexcept
    : sensor_(sensor), die_(die), who_am_i_(die == Die::gyro ? kGyroWhoAmI : kAccelWhoAmI) {
  reset();
}

// Non-zero reset values (the datasheet register mapping table's defaults; not re-checked
// against the PDF here, and only the fake depends on them: the driver writes every bit it
// checks). CTRL_REG1_G and CTRL_REG1_XM power up with the axes enabled but powered down
// (0x07); INT_CTRL_REG_M 0x08 (IEA: active-high);
// CTRL_REG5_XM 0x18, CTRL_REG6_XM 0x20, CTRL_REG7_XM 0x01 (magnetometer defaults).
uint8_t FakeDie::reset_value(uint8_t r) const noexcept {
  if (die_ == Die::gyro) {
    return r == lsm9ds0::reg(GyroRegister::CTRL_REG1_G) ? 0x07 : 0x00;
  }
  switch (static_cast<AccelRegister>(r)) {
    case AccelRegister::CTRL_REG1_XM: return 0x07;
    case AccelRegister::INT_CTRL_REG_M: return 0x08;
    case AccelRegister::CTRL_REG5_XM: return 0x18;
    case AccelRegister::CTRL_REG6_XM: return 0x20;
    case AccelRegister::CTRL_REG7_XM: return 0x01;
    default: return 0x00;
  }
}

void FakeDie::reset() noexcept {
  for (unsigned r = 0; r < regs_.size(); ++r) regs_[r] = reset_value(static_cast<uint8_t>(r));
}

double FakeDie::odr_hz() const noexcept {
  return die_ == Die::gyro ? gyro_odr_hz(regs_[lsm9ds0::reg(GyroRegister::CTRL_REG1_G)])
                           : accel_odr_hz(regs_[lsm9ds0::reg(AccelRegister::CTRL_REG1_XM)]);
}

void FakeDie::write(std::span<const uint8_t> bytes) noexcept {
  if (bytes.empty()) return;
  auto_increment_ = (bytes[0] & kAutoIncrement) != 0;
  address_pointer_ = bytes[0] & 0x7F;
  for (std::size_t i = 1; i < bytes.size(); ++i) {
    const uint8_t r = address_pointer_;
    // Read-only registers (WHO_AM_I, STATUS, outputs) ignore writes.
    const bool read_only = r == 0x0F || r == kStatus || (r >= kOutFirst && r <= kOutLast);
    if (!read_only && !stuck_[r]) regs_[r] = bytes[i];
    if (auto_increment_) address_pointer_ = static_cast<uint8_t>((address_pointer_ + 1) & 0x7F);
  }
}

uint8_t FakeDie::register_value(uint8_t r, const DieReading& c) const noexcept {
  if (r == 0x0F) return who_am_i_;
  if (r == kStatus) {
    const uint64_t advanced = c.sample_index > last_read_index_ ? c.sample_index - last_read_index_ : 0;
    uint8_t s = 0;
    if (advanced >= 1) s |= status::ZYXDA | 0x07;  // all three axes convert together
    if (advanced >= 2) s |= status::ZYXOR | 0x70;
    return s;
  }
  if (r >= kOutFirst && r <= kOutLast) {
    const unsigned k = r - kOutFirst;
    const auto v = static_cast<uint16_t>(c.xyz[k / 2]);
    return static_cast<uint8_t>(k % 2 == 0 ? v & 0xFF : v >> 8);
  }
  return regs_[r];
}

void FakeDie::read(std::span<uint8_t> out, SampleSource& source, int64_t now_ns) noexcept {
  // One conversion per read message: with BDU set the chip holds the outputs while a
  // multi-byte read is in progress, so one burst never mixes two conversions.
  // Only a read that reaches STATUS or the outputs asks the source for the newest conversion;
  // a frozen die keeps serving the conversion it served last: its index stops advancing.
  const unsigned first = address_pointer_;
  const unsigned last = auto_increment_ ? first + static_cast<unsigned>(out.size()) - 1 : first;
  const bool touches_data = !out.empty() && first <= kOutLast && last >= kStatus;
  if (touches_data && !frozen_) last_served_ = source.latest(sensor_, die_, now_ns, odr_hz());
  const DieReading c = last_served_;
  bool read_z_high = false;
  for (uint8_t& byte : out) {
    byte = register_value(address_pointer_, c);
    if (address_pointer_ == kOutLast) read_z_high = true;
    if (auto_increment_) address_pointer_ = static_cast<uint8_t>((address_pointer_ + 1) & 0x7F);
  }
  // ZYXDA clears once the newest data has been read out (through OUT_Z_H).
  if (read_z_high) {
    last_read_index_ = c.sample_index;
    data_read_ns_ = now_ns;  // the data-ready level falls with ZYXDA
  }
}

}  // namespace cubed::lsm9ds0
