// The service's own sections of cubed.toml: [service], [shm], [bus], [data_ready]. Field names
// are the TOML keys; each comment gives unit, range and default (the loader enforces exactly
// these, config/read_service.cpp). The bus device and sensor addresses live in
// lsm9ds0::Params (the driver's struct), read from [bus] and [bus.sensor1] / [bus.sensor2].
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "hw/i2c_adapter_model.hpp"

namespace cubed::config {

// A period or deadline given in milliseconds (the configuration's unit), as the loop and the
// segment count time: integer nanoseconds of CLOCK_MONOTONIC, rounded to the nearest.
[[nodiscard]] inline int64_t ms_to_ns(double ms) noexcept { return static_cast<int64_t>(std::llround(ms * 1e6)); }

struct ServiceParams {
  // The one period the chips give: sensor 1's accelerometer, whose data-ready clocks the loop,
  // converts at the fixed 200 Hz the driver writes (CTRL_REG1_XM AODR, lsm9ds0/config_table.hpp).
  static constexpr double kChipPeriodMs = 5.0;
  double period_ms = kChipPeriodMs;  // ms, exactly kChipPeriodMs: the data-ready period
  // Edge to published; later counts as a miss. "auto" (the default): learnt from the measured
  // burst over the first seconds (service/loop/deadline.hpp); or a number of ms in (0, period_ms].
  bool deadline_auto = true;
  double deadline_ms = 1.0;    // ms, when not deadline_auto
  int priority = 80;           // SCHED_FIFO, [1, 99]: above PREEMPT_RT's irq threads (50)
  int cpu = 1;                 // CPU to pin the loop to, [-1, 1023]; -1 = no pinning
  bool allow_non_rt = false;   // true: run degraded when RT set-up fails (header: rt_degraded)
  bool cpu_dma_latency = true; // hold /dev/cpu_dma_latency at 0 like cyclictest
  bool watchdog = true;        // send WATCHDOG=1 at half of WatchdogSec= when systemd asks for it;
                               // false: never, whatever systemd asks

  [[nodiscard]] int64_t period_ns() const noexcept { return ms_to_ns(period_ms); }
  [[nodiscard]] int64_t deadline_ns() const noexcept { return ms_to_ns(deadline_ms); }
  [[nodiscard]] double period_s() const noexcept { return period_ms * 1e-3; }
};

struct ShmParams {
  // POSIX shm name, "/" then 1..250 characters, no further "/" (cubed/shm/names.hpp: NAME_MAX
  // with the writer's ".lock"), and so must every name derived from it. Default "/cubed.state".
  std::string name = "/cubed.state";
  // The motor driver's report (shm::MotorReport: wheel speed, applied torque, brake), read every
  // cycle as the estimator's drive input and published with each sample. Written by whoever
  // drives the motor: cube-balancer's hardware actuator on the cube, the simulated motor driver
  // on the simulated cube. A POSIX shm name; "" (the default) = name + ".motor".
  std::string motor_channel;
  [[nodiscard]] std::string motor_channel_name() const { return motor_channel.empty() ? name + ".motor" : motor_channel; }
};

struct BusParams {
  enum class Kind : uint8_t { linux_i2c, fake };
  Kind kind = Kind::linux_i2c;  // "linux" (/dev/i2c-N) | "fake" (register-level LSM9DS0 model); required
  // The adapter's timeout (I2C_TIMEOUT), ms, [10, 1000], a multiple of 10 (the kernel's unit):
  // a hung transfer costs this long. Default 10 = two periods.
  uint32_t timeout_ms = 10;
  bool emulate_bus_time = true; // fake only: a transfer takes as long as on the wire at bus_clock_hz
  // fake only: whose kernel driver's rules the fake's transfers obey (hw/i2c_adapter_model.hpp):
  // "bcm2835" (Pi Zero to 4, the default), "designware" (Pi 5), "generic" (any message list).
  hw::I2cAdapterModel controller = hw::I2cAdapterModel::bcm2835;
  // fake only: the cost of one ioctl(I2C_RDWR) beyond its wire time, µs, [0, 1000], default 50.
  uint32_t transfer_overhead_us = 50;
  // fake only: SCL below the configured rate as a Pi's scaled core clock makes it
  // (hw/i2c_adapter_model.hpp): "none" (default), "pi3" (0.625 of it), "pi4" (half, after 2 s).
  hw::CoreClockScaling core_clock_scaling = hw::CoreClockScaling::none;
};

struct DataReadyParams {
  enum class Kind : uint8_t { gpio, timer };
  Kind kind = Kind::gpio;       // "gpio" (the IMU's DRDY line) | "timer" (timerfd at period_ms); required
  std::string chip;             // gpio: "/dev/gpiochip0", "gpiochip0" or a label ("pinctrl-bcm2711"); required
  uint32_t line = 0;            // gpio: line offset on that chip, [0, 1023]; required
  // No edge by this many periods after the last one (or the last poll): poll the sensors by
  // their STATUS registers instead. The LSM9DS0's data-ready is a level that stays high until
  // the data are read, so after one lost edge no further edge comes until the poll reads them:
  // the poll must come soon (a quarter period late), not after whole periods: from 2 on a lost
  // edge would cost a sample, and a gap that cube-balancer takes for a late cubed. (1, 2), 1.25.
  double timeout_periods = 1.25;
  // timer only, fault injection for tests: drop this fraction of edges at random (the
  // interrupt is lost, the level stays high), [0, 0.5], default 0; and/or every n-th edge,
  // [0, 1000000], 0 = none.
  double drop_fraction = 0.0;
  uint32_t drop_every_nth = 0;
  // timer only, fault injection for tests: every n-th edge's interrupt arrives late by
  // delay_periods (its timestamp stays the conversion's), as a delayed interrupt thread's does:
  // the loop may poll that conversion first. [0, 1000000], 0 = none; (0, 1) periods, 0.5.
  uint32_t delay_every_nth = 0;
  double delay_periods = 0.5;
};

}  // namespace cubed::config
