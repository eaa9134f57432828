#include "sim/cube_sim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sim/counter_random.hpp"

namespace cubed::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr int64_t kHistoryNs = 250'000'000;  // far more than the slowest die's period

DieClock make_clock(const SensorModelParams& p, unsigned sensor, lsm9ds0::Die die) {
  const bool locked = sensor == 0 && die == lsm9ds0::Die::accel;  // its DRDY is the loop's edge
  const uint64_t stream = 0xC10C0 + sensor * 2 + static_cast<unsigned>(die);
  const double error = p.clock_error_max * (2.0 * uniform01(p.seed, stream, 0) - 1.0);
  const double phase = p.clock_phase >= 0.0 ? p.clock_phase : p.clock_error_max > 0.0 ? uniform01(p.seed, stream, 1) : 0.0;
  return DieClock(error, phase, locked);
}

int64_t checked_step_ns(const PlantParams& p) {
  validate(p);
  return std::llround(p.substep_s * 1e9);
}

}  // namespace

CubeSimulator::CubeSimulator(const PlantParams& plant, const SensorModelParams& sensors, std::unique_ptr<Scenario> scenario)
    : plant_(plant),
      // `scenario` is still the argument here: scenario_ is declared (and moved into) after sensors_.
      sensors_(sensors, plant.gravity_m_s2, plant.theta_deg * kDegToRad,
               scenario ? scenario->cube_frame_up() : std::nullopt),
      scenario_(std::move(scenario)),
      history_(static_cast<std::size_t>(kHistoryNs / checked_step_ns(plant)) + 2, checked_step_ns(plant)),
      step_ns_(checked_step_ns(plant)),
      dies_{DieSlot{make_clock(sensors, 0, lsm9ds0::Die::gyro), {}}, DieSlot{make_clock(sensors, 0, lsm9ds0::Die::accel), {}},
            DieSlot{make_clock(sensors, 1, lsm9ds0::Die::gyro), {}}, DieSlot{make_clock(sensors, 1, lsm9ds0::Die::accel), {}}} {
  if (scenario_) {
    plant_.set_state(scenario_->initial_state());
    last_inputs_ = scenario_->command(0.0, plant_.state(), last_inputs_).inputs;
  }
  record();
}

void CubeSimulator::record() noexcept {
  const PlantState& s = plant_.state();
  const double phi_ddot = last_inputs_.held ? last_inputs_.held_phi_ddot : plant_.phi_ddot(s, last_inputs_);
  history_.push({{plant_t_ns_, s.phi, s.phi_dot, phi_ddot}, s.wheel_speed});
}

void CubeSimulator::anchor(int64_t t0_ns) noexcept {
  anchor_ns_ = t0_ns;
  anchored_ = true;
}

void CubeSimulator::ensure_anchor(int64_t now_ns) noexcept {
  if (!anchored_) {
    anchor(now_ns);
  }
}

void CubeSimulator::apply_impulse(double angular_impulse_nms) noexcept {
  // fetch_add on atomic<double> is C++20; a CAS loop keeps it lock-free on every target.
  double expected = pending_impulse_nms_.load(std::memory_order_relaxed);
  while (!pending_impulse_nms_.compare_exchange_weak(expected, expected + angular_impulse_nms, std::memory_order_relaxed)) {
  }
}

void CubeSimulator::advance_to(int64_t now_ns) noexcept {
  ensure_anchor(now_ns);
  const int64_t target = now_ns - anchor_ns_;
  while (plant_t_ns_ < target) {
    PlantInputs external;
    external.motor_torque_nm = motor_torque_nm_.load(std::memory_order_relaxed);
    external.brake = brake_.load(std::memory_order_relaxed);
    external.motor_enabled = motor_enabled_.load(std::memory_order_relaxed);
    double impulse = pending_impulse_nms_.exchange(0.0, std::memory_order_relaxed);
    ScenarioCommand command{external, 0.0};
    if (scenario_) {
      command = scenario_->command(static_cast<double>(plant_t_ns_) * 1e-9, plant_.state(), external);
    }
    impulse += command.impulse_nms;
    if (impulse != 0.0 && !command.inputs.held) {
      plant_.apply_impulse(impulse);
    }
    last_inputs_ = command.inputs;
    // The torque Plant::derivative applies (the same enable and clamp), held over the sub-step.
    const double max_nm = plant_.params().motor_max_torque_nm;
    const double applied_nm =
        command.inputs.motor_enabled ? std::clamp(command.inputs.motor_torque_nm, -max_nm, max_nm) : 0.0;
    ++drive_totals_.substeps;
    drive_totals_.motor_torque_sum_nm += applied_nm;
    drive_totals_.braked_substeps += command.inputs.brake ? 1 : 0;
    plant_.step(command.inputs);
    plant_t_ns_ += step_ns_;
    record();
  }
}

lsm9ds0::DieReading CubeSimulator::latest(unsigned sensor, lsm9ds0::Die die, int64_t now_ns, double odr_hz) noexcept {
  advance_to(now_ns);
  DieSlot& d = dies_[slot(sensor, die)];
  const int64_t t = now_ns - anchor_ns_;
  const uint64_t index = d.clock.newest_index(t, odr_hz);
  if (index != d.reading.sample_index) {
    const StateSample s = history_.at(d.clock.conversion_time_ns(index));
    const auto raw = sensors_.convert(sensor & 1u, die, Kinematics{s.phi, s.phi_dot, s.phi_ddot}, index);
    d.reading.sample_index = index;
    for (unsigned a = 0; a < 3; ++a) {
      d.reading.xyz[a] = raw[a];
    }
  }
  return d.reading;
}

Truth CubeSimulator::truth_at(int64_t t_ns) noexcept {
  advance_to(t_ns);
  Truth truth{history_.at(t_ns - anchor_ns_), plant_.params().theta_deg * kDegToRad};
  truth.t_ns += anchor_ns_;
  return truth;
}

int64_t CubeSimulator::conversion_time_ns(unsigned sensor, lsm9ds0::Die die, uint64_t sample_index) const noexcept {
  return dies_[slot(sensor, die)].clock.conversion_time_ns(sample_index) + anchor_ns_;
}

double CubeSimulator::die_period_ns(unsigned sensor, lsm9ds0::Die die) const noexcept {
  return dies_[slot(sensor, die)].clock.period_ns();
}

}  // namespace cubed::sim
