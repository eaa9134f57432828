#include "sim/commanded_plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include <cubed/shm/segment_error.hpp>

namespace cubed::sim {

CommandedPlant::CommandedPlant(CubeSimulator& simulator, CommandedPlantParams params)
    : sim_(simulator),
      params_(std::move(params)),
      report_(shm::ChannelWriter<shm::MotorReport>::create(params_.motor_channel, params_.period_ns)),
      command_(params_.command_channel, [](const std::string& event) {
        std::fprintf(stderr, "cubed: motor driver: commands: %s\n", event.c_str());
      }) {
  // Off until a controller commands otherwise (a real driver powers up disabled).
  sim_.set_motor_enabled(false);
  sim_.set_motor_torque(0.0);
  sim_.set_brake(false);
}

lsm9ds0::DieReading CommandedPlant::latest(unsigned sensor, lsm9ds0::Die die, int64_t now_ns, double odr_hz) noexcept {
  // One burst reads four dies within ~1 ms: one update per burst is the driver's rate.
  if (now_ns - last_update_ns_ >= params_.period_ns / 2) update(now_ns);
  return sim_.latest(sensor, die, now_ns, odr_hz);
}

shm::DriverWatchdog CommandedPlant::judge(int64_t now_ns, shm::MotorCommand& cmd) noexcept {
  using shm::DriverWatchdog;
  switch (command_.read(cmd)) {
    case shm::FollowResult::ok: break;
    case shm::FollowResult::busy: return DriverWatchdog::busy;
    case shm::FollowResult::absent:
    case shm::FollowResult::stopped: return DriverWatchdog::absent;
  }
  if (cmd.seq == 0) return DriverWatchdog::never;
  const int64_t age_ns = now_ns - cmd.time_ns;
  // Older than 2 periods, or from the future (a corrupt time): the controller is not alive.
  if (age_ns > 2 * params_.period_ns || age_ns < -params_.period_ns) return DriverWatchdog::stale;
  return DriverWatchdog::ok;
}

void CommandedPlant::update(int64_t now_ns) noexcept {
  last_update_ns_ = now_ns;

  shm::MotorCommand cmd{};
  watchdog_ = judge(now_ns, cmd);
  if (watchdog_ == shm::DriverWatchdog::ok) {
    bad_ = false;
  } else {
    if (!bad_) bad_since_ns_ = now_ns;
    bad_ = true;
    // An absent channel the follower looks for by itself; one that went quiet may be a
    // restarted balancer's old segment: look for a new one after kReopenAfterNs.
    if (watchdog_ != shm::DriverWatchdog::absent && now_ns - bad_since_ns_ >= kReopenAfterNs) {
      bad_since_ns_ = now_ns;
      command_.reopen();
    }
  }

  const bool ok = watchdog_ == shm::DriverWatchdog::ok;
  // A real driver applies a command when it is written, not at the next sensor read: run the
  // plant with the old inputs up to the command's write time, then with the new ones. Applied
  // at the read instead, a torque step fell inside the burst, after sensor 1's conversion and
  // before sensor 2's, so the two accelerometers disagreed and the sample was implausible.
  if (ok && cmd.time_ns < now_ns) sim_.advance_to(cmd.time_ns);  // never goes backwards
  motor_enabled_ = ok && (cmd.flags & shm::kMotorEnable) != 0 && std::isfinite(cmd.torque_nm);
  const bool brake = ok && (cmd.flags & shm::kBrakeOn) != 0;
  const double max_nm = sim_.plant().params().motor_max_torque_nm;
  const double torque_nm = motor_enabled_ ? std::clamp(cmd.torque_nm, -max_nm, max_nm) : 0.0;
  sim_.set_motor_enabled(motor_enabled_);
  sim_.set_motor_torque(torque_nm);
  sim_.set_brake(brake);
  sim_.advance_to(now_ns);  // the wheel speed below is the one at now_ns

  shm::MotorReport report{};
  report.seq = ++report_seq_;
  report.time_ns = now_ns;
  report.wheel_speed_rad_s = sim_.plant().state().wheel_speed;
  report.applied_torque_nm = torque_nm;
  report.command_seq = ok ? cmd.seq : 0;
  report.flags = (motor_enabled_ ? shm::kReportMotorEnabled : 0U) | (brake ? shm::kReportBrakeOn : 0U) |
                 (ok ? 0U : shm::kReportWatchdog);
  report.watchdog = static_cast<uint32_t>(watchdog_);
  report_.publish(report);
}

}  // namespace cubed::sim
