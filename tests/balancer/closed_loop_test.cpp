// The balancer closed around the simulated cube: jump-up from a face, balance, recover from a
// tap; and the motor off within 2 periods of the state source dying (kill -9).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "balancer_config.hpp"
#include "balancer_loop.hpp"
#include "sim_actuator.hpp"
#include "sim_cube.hpp"
#include "stall_probe.hpp"

namespace cubed::test {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr int kProbePriority = 90;  // above the plant thread's 89 and the balancer's 88

balancer::BalancerConfig shipped_config() {
  return balancer::load_balancer_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/balancer.toml");
}

TEST(ClosedLoop, JumpsUpFromAFaceBalancesAndRecoversFromATap) {
  const std::string name = unique_name("loop");
  SimCube cube(name, "external:-45");
  balancer::BalancerConfig cfg = shipped_config();
  cfg.channels.state = name;
  cfg.channels.command.clear();
  cfg.channels.motor.clear();

  std::atomic<bool> stop{false};
  std::atomic<double> cube_phi_deg{0.0};
  double sum_sq = 0.0, max_after_tap = 0.0, max_abs = 0.0;
  int n = 0, after = 0;
  int64_t t0 = 0, balanced_at = -1;
  bool tapped = false;
  bool recovered = false;
  balancer::Requests requests;
  std::atomic<bool> plant_rt{false};
  std::thread plant([&] {
    plant_rt = try_realtime(89);
    cube.run(stop, [&](SimCube& c) {
      const sim::Truth& t = c.truth();
      cube_phi_deg = t.phi * kRadToDeg;
      if (t0 == 0) t0 = t.t_ns;
      const double s = static_cast<double>(t.t_ns - t0) * 1e-9;
      if (balanced_at < 0 && std::abs(t.phi) < 2.0 / kRadToDeg && s > 1.0) balanced_at = t.t_ns;
      if (balanced_at < 0) return;
      const double since = static_cast<double>(t.t_ns - balanced_at) * 1e-9;
      if (since > 2.0 && since <= 22.0) {  // 20 s of balancing, after the catch has settled
        sum_sq += t.phi * t.phi;
        max_abs = std::max(max_abs, std::abs(t.phi));
        ++n;
      } else if (since > 22.0 && !tapped) {
        c.simulator().apply_impulse(0.01);  // ≈ 0.7 rad/s on the body, as the balance scenario's taps
        tapped = true;
      } else if (tapped && since <= 25.0) {
        max_after_tap = std::max(max_after_tap, std::abs(t.phi));
        if (since > 24.0) recovered = std::abs(t.phi) < 1.0 / kRadToDeg;
        ++after;
      } else if (since > 25.0) {
        stop = true;
      }
      if (s > 40.0) stop = true;  // never hang the suite
    });
  });
  shm::SegmentReader reader = shm::SegmentReader::open(name);
  balancer::SimActuator actuator(cfg.command_channel(), cfg.motor_channel(), SimCube::kPeriodNs);
  balancer::BalancerLoop loop(cfg, reader, actuator, requests);
  requests.start = true;
  const bool loop_rt = try_realtime(88);
  balancer::Mode seen = loop.mode();
  balancer::FaultReason first_fault = balancer::FaultReason::none;
  while (!stop.load()) {
    loop.cycle();
    if (loop.mode() != seen) {
      seen = loop.mode();
      if (seen == balancer::Mode::fault && first_fault == balancer::FaultReason::none) first_fault = loop.reason();
      std::printf("balancer: %s (%s) at phi %.2f deg\n", balancer::to_string(seen), balancer::to_string(loop.reason()),
                  cube_phi_deg.load());
    }
  }
  requests.terminate = true;
  loop.cycle();
  plant.join();

  std::printf("simulated cube's longest publish gap %.3f ms (SCHED_FIFO: cube %s, balancer %s)\n",
              static_cast<double>(cube.max_gap_ns()) * 1e-6, plant_rt ? "yes" : "no", loop_rt ? "yes" : "no");
  const std::string missed = cube.missed_its_period(first_fault == balancer::FaultReason::stale_state ||
                                                        first_fault == balancer::FaultReason::wheel_report_stale);
  if (!missed.empty()) GTEST_SKIP() << missed;
  ASSERT_GE(balanced_at, 0) << "never came within 2° of upright; mode " << balancer::to_string(loop.mode())
                            << ", reason " << balancer::to_string(loop.reason());
  ASSERT_GT(n, 3000) << "balanced for less than 20 s: fell (mode " << balancer::to_string(loop.mode()) << ", "
                     << balancer::to_string(loop.reason()) << ")";
  const double rms_deg = std::sqrt(sum_sq / n) * kRadToDeg;
  std::printf("jump-up after %.2f s; |phi| RMS over 20 s: %.4f deg (max %.3f deg, %d samples); after a 0.01 N m s "
              "tap: max %.3f deg\n",
              static_cast<double>(balanced_at - t0) * 1e-9, rms_deg, max_abs * kRadToDeg, n, max_after_tap * kRadToDeg);
  EXPECT_LT(rms_deg, 0.5);
  EXPECT_TRUE(tapped);
  EXPECT_GT(max_after_tap, 0.5 / kRadToDeg) << "the tap did not move the cube: the test measured nothing";
  EXPECT_TRUE(recovered) << "not back within 1° 2 s after the tap";
}

// The state's writer as a forked child (a process, so kill -9 and SIGSTOP are real): the
// simulated cube upright, beside this process's balancer, which balances it for 1 s first.
class BesideAForkedCube {
 public:
  explicit BesideAForkedCube(const char* what) : name_(unique_name(what)) {
    child_ = ::fork();
    if (child_ == 0) {
      try_realtime(89);
      SimCube cube(name_, "external:0");  // upright, so the balancer balances at once
      std::atomic<bool> never{false};
      cube.run(never, [](SimCube&) {});
      _exit(0);
    }
  }
  // Whatever ends the test (an ASSERT returns early), the simulated service must not outlive
  // it: it would keep ctest's output pipe open until the test's timeout.
  ~BesideAForkedCube() {
    if (child_ > 0) {
      ::kill(child_, SIGKILL);
      ::waitpid(child_, nullptr, 0);
    }
    // Killed, the writer could not unlink its segment and the driver's channel: do it here, so
    // runs do not pile up objects in /dev/shm.
    ::shm_unlink(name_.c_str());
    ::shm_unlink((name_ + ".motor").c_str());
  }
  pid_t child() const { return child_; }
  const std::string& name() const { return name_; }

  shm::SegmentReader open_state() const {
    for (int i = 0;; ++i) {
      try {
        return shm::SegmentReader::open(name_);
      } catch (const shm::SegmentError&) {
        if (i > 200) throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }

 private:
  std::string name_;
  pid_t child_ = -1;
};

// ... and this process's balancer beside it on the shipped config, over the simulated driver.
struct BalancerBesideAForkedCube {
  explicit BalancerBesideAForkedCube(const char* what)
      : cube(what), reader(cube.open_state()), cfg(config_for(cube.name())),
        actuator(cfg.command_channel(), cfg.motor_channel(), SimCube::kPeriodNs),
        loop(cfg, reader, actuator, requests) {}

  static balancer::BalancerConfig config_for(const std::string& state) {
    balancer::BalancerConfig c = shipped_config();
    c.channels.state = state;
    return c;
  }

  // The simulated driver's channel, then balancing for 1 s without a fault. A stall of this
  // shared machine can make the balancer fault (as it must) before that; start it again then,
  // up to 10 s: what is measured is what comes next, not the machine. "" or what failed.
  std::string balance_for_a_second() {
    for (int i = 0; !actuator.reopen_motor_channel(); ++i) {
      if (i >= 500) return "the simulated motor driver's channel did not appear within 5 s";
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    try_realtime(88);
    int64_t balancing_since = 0;
    int restarts = 0;
    requests.start = true;
    for (const int64_t give_up = shm::monotonic_ns() + 10'000'000'000; shm::monotonic_ns() < give_up;) {
      if (loop.mode() == balancer::Mode::fault) {
        requests.start = true;
        ++restarts;
        balancing_since = 0;
      }
      loop.cycle();
      const int64_t now = shm::monotonic_ns();
      if (loop.mode() == balancer::Mode::balance && balancing_since == 0) balancing_since = now;
      if (balancing_since != 0 && now - balancing_since >= 1'000'000'000) break;
    }
    if (restarts > 0) std::printf("note: %d restarts before 1 s of balancing (faults on this machine)\n", restarts);
    if (loop.mode() == balancer::Mode::balance) return "";
    const balancer::WheelReading wheel = actuator.wheel_speed(0);
    return std::string("not balancing: ") + balancer::to_string(loop.reason()) + "; wheel report ok " +
           std::to_string(wheel.ok) + ", age " + std::to_string((shm::monotonic_ns() - wheel.time_ns) * 1e-6) + " ms";
  }

  BesideAForkedCube cube;
  shm::SegmentReader reader;
  balancer::BalancerConfig cfg;
  balancer::SimActuator actuator;
  balancer::Requests requests;
  balancer::BalancerLoop loop;
};

// kill -9 of the state's writer: the balancer finds it gone (not late) and turns the motor
// off within 2 periods of the last sample (a zombie until this test reaps it: gone too).
TEST(ClosedLoop, KillMinus9OfTheServiceTurnsTheMotorOffWithinTwoPeriods) {
  BalancerBesideAForkedCube b("kill");
  const pid_t child = b.cube.child();
  ASSERT_GT(child, 0);
  const std::string why = b.balance_for_a_second();
  ASSERT_EQ(why, "");
  balancer::BalancerLoop& loop = b.loop;
  shm::SegmentReader& reader = b.reader;
  const balancer::BalancerConfig& cfg = b.cfg;

  auto command = shm::ChannelReader<shm::MotorCommand>::open(cfg.command_channel());
  std::atomic<bool> done{false};
  std::thread balancer_thread([&] {
    try_realtime(88);
    while (!done.load()) loop.cycle();
  });
  const uint64_t held_before = loop.status().held_cycles;
  // The bounds below are the logic's plus what the machine stalled meanwhile (docs/testing.md
  // "Timing bounds"): the probe runs above the plant's and the balancer's priorities.
  const latency::StallProbe probe(kProbePriority, 1'000'000);
  ::kill(child, SIGKILL);
  const int64_t killed_ns = shm::monotonic_ns();
  shm::MotorCommand c{};
  int64_t off_ns = 0;
  while (shm::monotonic_ns() - killed_ns < 1'000'000'000) {
    if (command.read(c) == shm::ReadResult::ok && (c.flags & shm::kMotorEnable) == 0) {
      off_ns = shm::monotonic_ns();
      break;
    }
  }
  done = true;
  balancer_thread.join();
  ASSERT_NE(off_ns, 0) << "the motor stayed enabled for 1 s after kill -9";
  shm::State last{};
  ASSERT_EQ(reader.read_state(last), shm::ReadResult::ok);
  const double kill_to_off_ms = static_cast<double>(off_ns - killed_ns) * 1e-6;
  const double last_sample_to_off_ms = static_cast<double>(c.time_ns - last.publish_time_ns) * 1e-6;
  const double stall_ms =
      static_cast<double>(probe.longest_ending_between(last.publish_time_ns, off_ns + 1'000'000)) * 1e-6;
  std::printf("kill -9 -> motor off: %.3f ms (last sample -> off command: %.3f ms; 2 periods = 10 ms); the "
              "machine's longest stall meanwhile %.3f ms (probe %s)\n",
              kill_to_off_ms, last_sample_to_off_ms, stall_ms, probe.realtime() ? "SCHED_FIFO" : "not real-time");
  EXPECT_EQ(loop.mode(), balancer::Mode::fault);
  EXPECT_EQ(loop.reason(), balancer::FaultReason::writer_lost) << "a killed writer is lost, not late";
  EXPECT_EQ(c.reason, static_cast<uint32_t>(balancer::FaultReason::writer_lost));
  EXPECT_EQ(loop.status().writer_lost, 1u);
  EXPECT_EQ(loop.status().held_cycles, held_before) << "nothing held for a dead writer";
  // The logic's bound: the deadline is 2 periods after the last sample, plus one sleep step
  // (100 µs) and some scheduling slack, plus any stall of the machine in between.
  EXPECT_LT(last_sample_to_off_ms, 10.0 + 5.0 + stall_ms);
  EXPECT_LT(kill_to_off_ms, 50.0 + stall_ms);
}

// A writer that is alive but late (stopped by SIGSTOP: a stall, a debugger): a short stall
// is ridden through with the output held; a long one turns the motor off as a stale state,
// max_late_periods after the 2-period deadline, never as a lost writer.
TEST(ClosedLoop, ALateServiceIsRiddenThroughAndAHungOneTurnsTheMotorOff) {
  BalancerBesideAForkedCube b("late");
  const pid_t child = b.cube.child();
  ASSERT_GT(child, 0);
  const std::string why = b.balance_for_a_second();
  ASSERT_EQ(why, "");
  balancer::BalancerLoop& loop = b.loop;
  shm::SegmentReader& reader = b.reader;
  const balancer::BalancerConfig& cfg = b.cfg;

  std::atomic<bool> done{false};
  std::atomic<int64_t> fault_ns{0};
  std::thread balancer_thread([&] {
    try_realtime(88);
    while (!done.load()) {
      loop.cycle();
      if (loop.mode() == balancer::Mode::fault && fault_ns.load() == 0) fault_ns = shm::monotonic_ns();
    }
  });
  struct Join {
    std::atomic<bool>& done;
    std::thread& t;
    ~Join() {
      done = true;
      t.join();
    }
  } join{done, balancer_thread};

  // 14 ms stopped: the gap is 14..19 ms, over the 10 ms deadline, inside the 25 ms allowance.
  // The machine's own stalls add to both gaps (docs/testing.md "Timing bounds"): the probe runs
  // above the plant's and the balancer's priorities.
  const latency::StallProbe probe(kProbePriority, 1'000'000);
  const uint64_t late_before = loop.status().late_samples;
  const int64_t first_stop_ns = shm::monotonic_ns();
  ::kill(child, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(14));
  ::kill(child, SIGCONT);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  if (fault_ns.load() != 0) {
    // A fault is right if the machine stalled long enough to carry the gap past the allowance
    // (19 ms at most of it is the stop and a period); then nothing after it can be checked.
    const int64_t allowance_ns = SimCube::kPeriodNs * (2 + cfg.limits.max_late_periods);
    const int64_t stall_ns = probe.longest_ending_between(first_stop_ns, fault_ns.load());
    ASSERT_GE(stall_ns, allowance_ns - 19'000'000)
        << "a 14 ms stall faulted: " << balancer::to_string(loop.reason()) << "; the machine's longest stall "
        << stall_ns << " ns explains no fault";
    GTEST_SKIP() << "the machine stalled " << stall_ns * 1e-6 << " ms beside the 14 ms stop: "
                 << probe.describe(first_stop_ns, fault_ns.load(), first_stop_ns);
  }
  EXPECT_GT(loop.status().late_samples, late_before) << "the stall did not make a sample late";
  std::printf("a 14 ms stall of the writer: late samples %llu, output held %llu cycles, longest gap %.2f ms\n",
              static_cast<unsigned long long>(loop.status().late_samples),
              static_cast<unsigned long long>(loop.status().held_cycles),
              static_cast<double>(loop.status().longest_gap_ns) * 1e-6);

  // Hung (stopped for good, as far as the balancer can tell): off, as stale, not lost.
  ASSERT_EQ(loop.mode(), balancer::Mode::balance);
  ::kill(child, SIGSTOP);
  const int64_t stopped_ns = shm::monotonic_ns();
  while (fault_ns.load() == 0 && shm::monotonic_ns() - stopped_ns < 1'000'000'000)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  shm::State last{};
  ASSERT_EQ(reader.read_state(last), shm::ReadResult::ok);
  ::kill(child, SIGCONT);
  ASSERT_NE(fault_ns.load(), 0) << "the motor stayed on for 1 s with the writer stopped";
  const double off_after_ms = static_cast<double>(fault_ns.load() - last.publish_time_ns) * 1e-6;
  const double stall_ms =
      static_cast<double>(probe.longest_ending_between(last.publish_time_ns, fault_ns.load() + 1'000'000)) * 1e-6;
  std::printf("writer stopped: motor off %.2f ms after its last sample (2 + %u periods = %d ms); the machine's "
              "longest stall meanwhile %.3f ms\n",
              off_after_ms, cfg.limits.max_late_periods, 5 * (2 + static_cast<int>(cfg.limits.max_late_periods)),
              stall_ms);
  EXPECT_EQ(loop.reason(), balancer::FaultReason::stale_state) << "a stopped writer is late, not lost";
  EXPECT_EQ(loop.status().writer_lost, 0u);
  EXPECT_GE(off_after_ms, 5.0 * (2 + cfg.limits.max_late_periods) - 5.0);
  EXPECT_LT(off_after_ms, 5.0 * (2 + cfg.limits.max_late_periods) + 15.0 + stall_ms);
}

}  // namespace
}  // namespace cubed::test
