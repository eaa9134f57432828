// The cube simulator as the fake LSM9DS0 sees it: a SampleSource backed by the rigid-body
// plant, the sensor model and one free-running clock per die. Everything is allocated in the
// constructor; latest() runs inside the real-time loop's bus transfer and never allocates.
//
// Time: the first call to latest / advance_to / truth_at anchors scenario t = 0 at its now_ns
// (any CLOCK_MONOTONIC value), unless anchor() was called first. Give anchor() the fake
// data-ready timerfd's start time so sensor 1's accelerometer, which converts at exact
// multiples of 1/ODR from t = 0, converts exactly at the timerfd's edges.
//
// Threads: latest, advance_to, truth_at and anchor from one thread (the one driving the bus);
// the actuator calls (set_motor_torque, set_brake, set_motor_enabled, apply_impulse) from any
// thread — they are relaxed atomics read once per plant sub-step.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <utility>

#include "sim/sample_source.hpp"
#include "sim/die_clock.hpp"
#include "sim/plant.hpp"
#include "sim/scenario.hpp"
#include "sim/sensor_model.hpp"
#include "sim/state_history.hpp"

namespace cubed::sim {

// The plant's state at an instant (t_ns: CLOCK_MONOTONIC, anchor + scenario time) and the tilt.
struct Truth : logfmt::WheelMotion {
  double theta = 0.0;  // rad
};

// What the motor driver applied, summed over the plant sub-steps of one interval: taken at each
// edge, it gives the interval's mean torque and whether the brake acted in it (cube-sim's drive
// columns, logfmt/drive_columns.hpp).
struct DriveTotals {
  uint64_t substeps = 0;            // plant sub-steps taken
  double motor_torque_sum_nm = 0.0;  // Σ T_M the plant received per sub-step: 0 with the motor
                                     // disabled, clamped to motor_max_torque_nm (plant.cpp)
  uint64_t braked_substeps = 0;     // sub-steps with the brake engaged
};

class CubeSimulator final : public lsm9ds0::SampleSource {
 public:
  // scenario: drives the plant's inputs; nullptr = the external actuator calls, starting
  // upright at rest. Throws std::invalid_argument on bad parameters.
  CubeSimulator(const PlantParams& plant, const SensorModelParams& sensors, std::unique_ptr<Scenario> scenario = nullptr);

  lsm9ds0::DieReading latest(unsigned sensor, lsm9ds0::Die die, int64_t now_ns, double odr_hz) noexcept override;

  void anchor(int64_t t0_ns) noexcept;
  // Integrates the plant up to now_ns (never backwards).
  void advance_to(int64_t now_ns) noexcept;
  // The plant's state at t_ns (advancing first if needed); within the last ~0.25 s.
  Truth truth_at(int64_t t_ns) noexcept;

  // When conversion `sample_index` of that die happened, CLOCK_MONOTONIC ns (for tests and
  // for measuring the inter-die skew at an edge).
  int64_t conversion_time_ns(unsigned sensor, lsm9ds0::Die die, uint64_t sample_index) const noexcept;
  // The die's actual sample period (nominal 1/ODR with its frequency error), ns.
  double die_period_ns(unsigned sensor, lsm9ds0::Die die) const noexcept;

  void set_motor_torque(double torque_nm) noexcept { motor_torque_nm_.store(torque_nm, std::memory_order_relaxed); }
  void set_brake(bool engaged) noexcept { brake_.store(engaged, std::memory_order_relaxed); }
  void set_motor_enabled(bool enabled) noexcept { motor_enabled_.store(enabled, std::memory_order_relaxed); }
  // A tap on the body: angular impulse about the pivot, applied at the next sub-step. N m s.
  void apply_impulse(double angular_impulse_nms) noexcept;

  // The totals since the previous call (or t = 0) up to the plant's current time, then starts
  // the next interval: advance_to the edge first. Per interval, so long runs lose no precision.
  DriveTotals take_drive_totals() noexcept { return std::exchange(drive_totals_, DriveTotals{}); }

  const Plant& plant() const noexcept { return plant_; }
  const SensorModel& sensor_model() const noexcept { return sensors_; }
  bool anchored() const noexcept { return anchored_; }
  int64_t anchor_ns() const noexcept { return anchor_ns_; }

 private:
  struct DieSlot {
    DieClock clock;
    lsm9ds0::DieReading reading;  // cached conversion (registers hold it until the next)
  };
  static std::size_t slot(unsigned sensor, lsm9ds0::Die die) noexcept {
    return (sensor & 1u) * 2 + static_cast<std::size_t>(die);
  }
  void ensure_anchor(int64_t now_ns) noexcept;
  void record() noexcept;

  Plant plant_;
  SensorModel sensors_;  // before scenario_: built from the scenario's cube_frame_up()
  std::unique_ptr<Scenario> scenario_;
  StateHistory history_;
  int64_t step_ns_;
  int64_t plant_t_ns_ = 0;  // scenario time of the plant's state
  PlantInputs last_inputs_;
  DriveTotals drive_totals_;
  std::array<DieSlot, 4> dies_;
  bool anchored_ = false;
  int64_t anchor_ns_ = 0;
  std::atomic<double> motor_torque_nm_{0.0};
  std::atomic<bool> brake_{false};
  std::atomic<bool> motor_enabled_{true};
  std::atomic<double> pending_impulse_nms_{0.0};
};

}  // namespace cubed::sim
