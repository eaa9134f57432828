// cube-balancer --identify closed around the simulated cube (the real BalancerLoop, SimActuator
// and command channel; cubed's simulated motor driver; sim_cube.hpp), in real time: jump-up,
// then ~20 s of balancing with the identification experiment running. The balancer must never
// fault, |phi| must stay below the tilt limit, the falls and steps must happen, and cubeid's
// own fit of the resulting log (true phi, phi_dot, phi_ddot; the driver's reported wheel speed
// and applied torque, as cubestat --record joins them) must recover the plant's J and m l.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>
#include <vector>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>

#include "balancer_config.hpp"
#include "balancer_loop.hpp"
#include "dynamics_fit.hpp"
#include "sim_actuator.hpp"
#include "sim_cube.hpp"

namespace cubed::test {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kBalance_s = 20.0;      // of balancing, the experiment inside it
constexpr double kExperiment_s = 17.0;   // duration_s: then it must just keep balancing
constexpr double kWallGuard_s = 35.0;    // never hang the suite

struct Row {
  cubeid::IdSample sample;
  bool motor_enabled = false;
};

TEST(Identify, TheBalancerRunsTheExperimentAndCubeidRecoversThePlant) {
  const std::string name = unique_name("identify");
  SimCube cube(name, "external:-45");  // lying on a face: the experiment must wait for the jump-up
  balancer::BalancerConfig cfg =
      balancer::load_balancer_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/balancer.toml");
  cfg.channels.state = name;
  cfg.channels.command.clear();
  cfg.channels.motor.clear();
  cfg.identify.duration_s = kExperiment_s;
  const sim::PlantParams& plant = cube.simulator().plant().params();
  const double J = cube.simulator().plant().body_inertia_about_pivot();
  const double ml = cube.simulator().plant().gravity_torque_gain() / plant.gravity_m_s2;

  // The driver's report as cubed would record it beside the estimate, one row per sample.
  auto report = shm::ChannelReader<shm::MotorReport>::open(cfg.motor_channel());
  std::vector<Row> rows;
  rows.reserve(static_cast<std::size_t>(kWallGuard_s * 1e9 / SimCube::kPeriodNs) + 100);
  std::atomic<bool> stop{false};
  std::atomic<bool> plant_rt{false};
  std::thread plant_thread([&] {
    plant_rt = try_realtime(89);
    cube.run(stop, [&](SimCube& c) {
      const sim::Truth& t = c.truth();
      shm::MotorReport r{};
      if (report.read(r) != shm::ReadResult::ok) return;
      rows.push_back({{{t, r.wheel_speed_rad_s}, r.applied_torque_nm,
                       (r.flags & shm::kReportBrakeOn) != 0},
                      (r.flags & shm::kReportMotorEnabled) != 0});
    });
  });

  shm::SegmentReader reader = shm::SegmentReader::open(name);
  balancer::SimActuator actuator(cfg.command_channel(), cfg.motor_channel(), SimCube::kPeriodNs);
  balancer::Requests requests;
  balancer::BalancerLoop loop(cfg, reader, actuator, requests);
  requests.start = true;
  requests.identify = true;
  const bool loop_rt = try_realtime(88);
  const int64_t t0 = shm::monotonic_ns();
  int64_t balance_ns = 0, experiment_ns = 0;
  balancer::FaultReason first_fault = balancer::FaultReason::none;
  uint64_t falls_seen = 0;
  std::vector<int64_t> fall_starts_ns;  // when the loop entered each fall phase
  fall_starts_ns.reserve(64);
  bool began_before_balance = false;
  balancer::ExcitationPhase phase = balancer::ExcitationPhase::off;
  while (!stop.load()) {
    loop.cycle();
    const int64_t now = shm::monotonic_ns();
    if (loop.mode() == balancer::Mode::fault && first_fault == balancer::FaultReason::none) {
      first_fault = loop.reason();
      stop = true;
    }
    if (balance_ns == 0 && loop.mode() == balancer::Mode::balance) balance_ns = now;
    const balancer::Excitation& e = loop.excitation();
    if (balance_ns == 0 && e.phase() != balancer::ExcitationPhase::off) began_before_balance = true;
    if (e.phase() != phase) {
      if (phase == balancer::ExcitationPhase::off) experiment_ns = e.started_ns();
      if (e.phase() == balancer::ExcitationPhase::fall) {
        ++falls_seen;
        fall_starts_ns.push_back(now);
      }
      phase = e.phase();
    }
    if (balance_ns != 0 && static_cast<double>(now - balance_ns) * 1e-9 >= kBalance_s) stop = true;
    if (static_cast<double>(now - t0) * 1e-9 >= kWallGuard_s) stop = true;
  }
  const balancer::Mode final_mode = loop.mode();
  const balancer::Excitation e = loop.excitation();
  requests.terminate = true;
  loop.cycle();
  plant_thread.join();

  std::printf("simulated cube's longest publish gap %.3f ms (SCHED_FIFO: cube %s, balancer %s)\n",
              static_cast<double>(cube.max_gap_ns()) * 1e-6, plant_rt ? "yes" : "no", loop_rt ? "yes" : "no");
  const std::string missed = cube.missed_its_period(first_fault == balancer::FaultReason::stale_state ||
                                                        first_fault == balancer::FaultReason::wheel_report_stale);
  if (!missed.empty()) GTEST_SKIP() << missed;
  ASSERT_EQ(first_fault, balancer::FaultReason::none) << "the balancer faulted: " << balancer::to_string(first_fault)
                                                      << " in phase " << balancer::to_string(phase);
  ASSERT_NE(balance_ns, 0) << "never balanced: the jump-up failed";
  ASSERT_NE(experiment_ns, 0) << "the experiment never began";
  EXPECT_FALSE(began_before_balance) << "the experiment began before the jump-up was caught";
  EXPECT_EQ(final_mode, balancer::Mode::balance) << "after the experiment it must just keep balancing";
  EXPECT_EQ(e.phase(), balancer::ExcitationPhase::ended);
  EXPECT_EQ(e.ended_by(), balancer::ExcitationEnd::duration);

  // What the driver reported, from the catch on: falls are runs of "motor on, exactly 0 N m".
  double max_phi = 0, max_phi_in_falls = 0, max_phi_from_first_fall = 0;
  int report_falls = 0, run = 0;
  std::vector<cubeid::IdSample> samples;
  for (const Row& r : rows) {
    if (r.sample.t_ns < balance_ns) continue;
    max_phi = std::max(max_phi, std::abs(r.sample.phi));
    // The brake holds the wheel at 0 N m too (a jump-up's): not a fall.
    const bool zero = r.motor_enabled && r.sample.torque_nm == 0.0 && !r.sample.brake;
    run = zero ? run + 1 : 0;
    if (run == 10) {  // 50 ms at 0 N m: the LQR never sits at exactly 0 that long
      ++report_falls;
      std::printf("0 N m run from %.3f s after the catch\n", static_cast<double>(r.sample.t_ns - balance_ns) * 1e-9 - 0.045);
    }
    if (zero) max_phi_in_falls = std::max(max_phi_in_falls, std::abs(r.sample.phi));
    if (report_falls > 0) max_phi_from_first_fall = std::max(max_phi_from_first_fall, std::abs(r.sample.phi));
    if (r.sample.t_ns >= experiment_ns) samples.push_back(r.sample);
  }
  std::printf("experiment %.1f s after the catch: %llu falls (%d in the motor report, to %.2f deg at T_M = 0), "
              "%llu torque steps, %llu timed-out falls; max |phi| %.2f deg since the catch, %.2f deg since the first fall "
              "(limit %.0f deg)\n",
              static_cast<double>(experiment_ns - balance_ns) * 1e-9, static_cast<unsigned long long>(e.falls()),
              report_falls, max_phi_in_falls * kRadToDeg, static_cast<unsigned long long>(e.steps()),
              static_cast<unsigned long long>(e.falls_timed_out()), max_phi * kRadToDeg, max_phi_from_first_fall * kRadToDeg,
              cfg.limits.max_balance_phi_deg);
  for (int64_t t : fall_starts_ns) std::printf("fall phase from %.3f s after the catch\n", static_cast<double>(t - balance_ns) * 1e-9);
  EXPECT_LT(max_phi * kRadToDeg, cfg.limits.max_balance_phi_deg);
  EXPECT_GE(e.falls(), 2U);
  // Every fall the balancer began reached the driver (the last one may be cut short by duration_s).
  EXPECT_LE(static_cast<uint64_t>(report_falls), falls_seen);
  EXPECT_GE(static_cast<uint64_t>(report_falls) + 1, falls_seen);
  EXPECT_EQ(falls_seen, e.falls());
  EXPECT_GE(e.steps(), 20U);
  EXPECT_GT(max_phi_in_falls * kRadToDeg, 0.8 * cfg.identify.fall_deg) << "the falls did not fall";

  // The fit cubeid runs, on the plant's true state: exact to ~1e-4 (tests/cubeid); 1 % is room
  // for an interval whose torque straddles a command.
  const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {plant.gravity_m_s2, 0.7});
  std::printf("cubeid fit of %zu windows: J %.6f kg m^2 (plant %.6f, %+.2f %%), m l %.5f kg m (plant %.5f, %+.2f %%), "
              "C_b %.2e, C_w %.2e N m s; residual RMS %.4f rad/s\n",
              fit.windows, fit.inertia_kg_m2.value, J, 100 * (fit.inertia_kg_m2.value / J - 1),
              fit.mass_distance_kg_m.value, ml, 100 * (fit.mass_distance_kg_m.value / ml - 1),
              fit.pivot_friction_nm_s.value, fit.wheel_friction_nm_s.value, fit.residual_rms_rad_s);
  EXPECT_NEAR(fit.inertia_kg_m2.value / J, 1.0, 0.01);
  EXPECT_NEAR(fit.mass_distance_kg_m.value / ml, 1.0, 0.01);
}

}  // namespace
}  // namespace cubed::test
