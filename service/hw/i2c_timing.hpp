// Time a combined I²C transaction spends on the wire. Each byte (address or data) is 8 bits
// plus the ACK: 9 bit times, 22.5 µs at 400 kHz (NXP UM10204, the I²C-bus specification). Each
// START / repeated START and the final STOP count as one bit time. Controller gaps between
// messages are not counted.
#pragma once

#include <cstdint>
#include <span>

#include "hw/i2c_bus.hpp"

namespace cubed::hw {

struct I2cWireCount {
  uint32_t bytes = 0;       // address bytes + payload bytes (sub-addresses are payload)
  uint32_t conditions = 0;  // STARTs, repeated STARTs and the STOP
};

constexpr I2cWireCount i2c_wire_count(std::span<const I2cMessage> messages) noexcept {
  I2cWireCount c;
  for (const I2cMessage& m : messages) {
    c.bytes += 1u + m.len;  // the address byte, then the payload
    c.conditions += 1;      // START or repeated START
  }
  if (!messages.empty()) c.conditions += 1;  // STOP
  return c;
}

constexpr int64_t i2c_wire_time_ns(I2cWireCount c, uint32_t clock_hz) noexcept {
  const int64_t bits = int64_t{9} * c.bytes + c.conditions;
  return clock_hz == 0 ? 0 : bits * 1'000'000'000 / clock_hz;
}

constexpr int64_t i2c_wire_time_ns(std::span<const I2cMessage> messages, uint32_t clock_hz) noexcept {
  return i2c_wire_time_ns(i2c_wire_count(messages), clock_hz);
}

}  // namespace cubed::hw
