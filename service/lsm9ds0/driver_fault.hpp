// What went wrong talking to the chips, as plain data: the real-time path records it without
// formatting; describe() turns it into the operator's message outside the loop.
#pragma once

#include <cstdint>
#include <string>

#include "lsm9ds0/registers.hpp"

namespace cubed::lsm9ds0 {

struct DriverFault {
  enum class Kind : uint8_t {
    none,
    bus_error,  // the transfer returned -errno (a NACK is -ENXIO / -EREMOTEIO)
    whoami,     // the device answered WHO_AM_I with the wrong value
    mismatch,   // a configuration register read back wrong
  };
  Kind kind = Kind::none;
  unsigned sensor = 0;  // 0 = sensor 1, 1 = sensor 2
  Die die = Die::gyro;
  uint16_t address = 0;
  int error = 0;            // bus_error: −errno
  uint8_t reg = 0;          // whoami / mismatch: the register
  const char* reg_name = "";
  uint8_t read = 0;         // the value read
  uint8_t expected = 0;     // the value expected (mismatch: the bits that must be set)
  uint8_t expected_mask = 0xFF;  // mismatch: the bits that are checked
  // bus_error in a transfer that carried every die (the combined plan): the kernel does not
  // say which device failed, so `address` names none.
  bool combined = false;

  explicit operator bool() const noexcept { return kind != Kind::none; }

  // The two shapes a fault takes: a transfer that failed, and a register that read back wrong
  // (whoami: the expected value; mismatch: the bits that must be set, under `mask`).
  static constexpr DriverFault failed_transfer(unsigned sensor, Die die, uint16_t address, int error,
                                               bool combined) noexcept {
    DriverFault f = at(Kind::bus_error, sensor, die, address);
    f.error = error;
    f.combined = combined;
    return f;
  }
  static constexpr DriverFault wrong_register(Kind kind, unsigned sensor, Die die, uint16_t address, uint8_t reg,
                                              const char* reg_name, uint8_t read, uint8_t expected,
                                              uint8_t mask = 0xFF) noexcept {
    DriverFault f = at(kind, sensor, die, address);
    f.reg = reg;
    f.reg_name = reg_name;
    f.read = read;
    f.expected = expected;
    f.expected_mask = mask;
    return f;
  }

 private:
  static constexpr DriverFault at(Kind kind, unsigned sensor, Die die, uint16_t address) noexcept {
    DriverFault f;
    f.kind = kind;
    f.sensor = sensor;
    f.die = die;
    f.address = address;
    return f;
  }
};

// E.g. "/dev/i2c-1 0x6b (sensor 1 gyro): WHO_AM_I read 0x00, expected 0xd4", or
// "no device answered at 0x1d on /dev/i2c-1 (sensor 1 accel/mag): check wiring and `i2cdetect -y 1`".
std::string describe(const DriverFault& fault, const char* bus_name);

}  // namespace cubed::lsm9ds0
