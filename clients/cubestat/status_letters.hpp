#pragma once
// The compact status column: one fixed position per shm::Status bit (layout.hpp), the
// bit's letter when set and '.' when clear, like `ls -l` permissions, so columns line up
// and a change jumps out. `cubestat --help` explains the letters from the same table.
#include <array>
#include <cstdint>
#include <string>

#include <cubed/shm/layout.hpp>

namespace cubed::cubestat {

struct StatusLetter {
  uint32_t bit;
  char letter;
  const char* word;     // short name, for --watch
  const char* meaning;  // for --help
};

inline constexpr std::array<StatusLetter, 14> kStatusLetters = {{
    {shm::kValid, 'V', "valid", "valid: all outputs trustworthy, a controller may act on them"},
    {shm::kSensor1Ok, '1', "sensor1", "sensor 1 (radius r1) delivered a good sample"},
    {shm::kSensor2Ok, '2', "sensor2", "sensor 2 (radius r2) delivered a good sample"},
    {shm::kStale, 'S', "stale", "stale die: no new data this cycle (STATUS ZYXDA clear)"},
    {shm::kOverrun, 'O', "overrun", "overrun: a die overwrote an unread sample (STATUS ZYXOR)"},
    {shm::kSaturated, 'X', "saturated", "saturated: a raw value at the end of its full-scale range"},
    {shm::kImplausible, 'I', "implausible", "implausible: |s1 - mu*s2| != |1 - mu|*g check failed"},
    {shm::kBusError, 'B', "bus_error", "bus error: the I2C burst failed (NACK, timeout)"},
    {shm::kReconfigured, 'R', "reconfigured", "reconfigured: a register mismatch was found and rewritten"},
    {shm::kEdgeMissed, 'E', "edge_missed", "edge missed: no data-ready edge, the sensors were polled"},
    {shm::kWarmingUp, 'W', "warming_up", "warming up: filters have not converged yet"},
    {shm::kDeadlineMissed, 'D', "deadline_missed", "deadline missed: published after the configured deadline"},
    {shm::kDriveFresh, 'M', "motor_report", "motor report fresh: the driver's wheel speed and torque are current"},
    {shm::kBrakeHolding, 'H', "brake", "brake: the motor driver reported the wheel brake holding"},
}};

// Every bit the segment defines has a letter (keep in step with layout.hpp).
inline constexpr uint32_t kLetteredBits = [] {
  uint32_t m = 0;
  for (const StatusLetter& l : kStatusLetters) m |= l.bit;
  return m;
}();
static_assert(kLetteredBits == (shm::kBrakeHolding << 1) - 1);

// e.g. "V12..........." for kValid|kSensor1Ok|kSensor2Ok.
[[nodiscard]] std::string status_letters(uint32_t status);
// e.g. "V12M" for kValid|kSensor1Ok|kSensor2Ok|kDriveFresh: the letters of the set bits only,
// "+" after them when a bit without a letter is set, "-" when none is (the 80-column table).
[[nodiscard]] std::string status_set_letters(uint32_t status);
// e.g. "V12........... 0x0007": the letters and the whole mask (bits without a letter too).
[[nodiscard]] std::string status_column(uint32_t status);

}  // namespace cubed::cubestat
