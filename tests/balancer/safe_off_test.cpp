// The failure the safe-off exists for, modelled: a balancer holding the motor on is killed
// with -9; a Raspberry Pi keeps its released GPIO outputs at their last level and the sysfs PWM
// keeps its duty (the GPIO double's pins live in memory shared across fork and outlive the
// child; the PWM is a fake sysfs tree in a temporary directory). The test shows the motor is
// still on after the kill, then runs the safe-off (what `cube-balancer --safe-off` calls) and
// checks the safe state. Also: the safe-off command after an operator's bad edit of the
// config; the heartbeat toggles once per cycle whose writes all went through; a device that
// cannot be written is named and the others are still done; every motor-off of the running
// balancer puts the brake at brake_safe. The hardware actuator's and the safe-off's own
// sources, compiled against the libgpiod double of the API the build found.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <cubed/shm/clock.hpp>

#include "balancer_config.hpp"
#include "fake_gpiod.hpp"
#include "files.hpp"
#include "gpio_output.hpp"
#include "hardware_actuator.hpp"
#include "safe_off.hpp"

namespace cubed::balancer {
namespace {

namespace fs = std::filesystem;
namespace fake = cubed::test::fake_gpiod;

constexpr const char* kChip = "/dev/gpiochip0";
constexpr unsigned kEnable = 17, kBrake = 27, kHeartbeat = 22;

class SafeOff : public ::testing::Test {
 protected:
  SafeOff() : root_(fs::temp_directory_path() / ("balancer_safe_off." + std::to_string(::getpid()))) {
    fs::remove_all(root_);
    fs::create_directories(root_ / "pwmchip0" / "pwm1");
    for (const char* f : {"period", "duty_cycle", "enable"}) std::ofstream(root_ / "pwmchip0" / "pwm1" / f) << "0\n";
    std::ofstream(root_ / "speed") << "0\n";
    fake::reset({{kChip, "gpiochip0", "pinctrl-bcm2711", 58}});
    p_.pwm_chip = (root_ / "pwmchip0").string();
    p_.pwm_channel = 1;
    p_.pwm_period_ns = 50'000;
    p_.wheel_speed_path = (root_ / "speed").string();
    p_.enable_chip = p_.brake_chip = p_.heartbeat_chip = "gpiochip0";
    p_.enable_line = kEnable;
    p_.brake_line = kBrake;
  }
  ~SafeOff() override {
    fs::remove_all(root_);
    ::shm_unlink(motor_.c_str());  // a killed child could not unlink its channel
  }
  std::string pwm(const char* f) const { return test::first_line(root_ / "pwmchip0" / "pwm1" / f); }

  // The balancer's hardware path as open_hardware_actuator builds it, in this process.
  std::unique_ptr<HardwareActuator> open(bool heartbeat = false) const {
    auto enable = std::make_unique<GpioOutput>(p_.enable_chip, p_.enable_line, p_.enable_active_low,
                                               "cube-balancer enable", p_.enable_bias);
    auto brake = std::make_unique<GpioOutput>(p_.brake_chip, p_.brake_line, p_.brake_active_low, "cube-balancer brake",
                                              p_.brake_bias, p_.brake_safe_engaged);
    std::unique_ptr<GpioOutput> hb;
    if (heartbeat) hb = std::make_unique<GpioOutput>(p_.heartbeat_chip, kHeartbeat, false, "cube-balancer heartbeat");
    return std::make_unique<HardwareActuator>(p_, std::move(enable), std::move(brake), 0.4, motor_, 5'000'000,
                                              std::move(hb));
  }

  // A child that runs the motor at 0.3 N m (brake as given) every millisecond until killed;
  // returns once it has applied that at least once.
  pid_t start_motor_child(bool brake) {
    int ready[2];
    if (::pipe(ready) != 0) ADD_FAILURE() << "pipe";
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(ready[0]);
      try {
        const std::unique_ptr<HardwareActuator> a = open();
        bool told = false;
        for (;;) {
          if (!a->apply({true, 0.3, brake}, Mode::balance, FaultReason::none, shm::monotonic_ns())) _exit(3);
          if (!told && ::write(ready[1], "r", 1) == 1) told = true;
          ::usleep(1000);
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "child: %s\n", e.what());
        _exit(2);
      }
    }
    ::close(ready[1]);
    char c = 0;
    const bool up = ::read(ready[0], &c, 1) == 1;
    ::close(ready[0]);
    EXPECT_TRUE(up) << "the child did not start the motor";
    return pid;
  }

  fake::LineState line(unsigned offset) const { return fake::line_state(kChip, offset); }

  // kill -9, reaped as systemd reaps its main process before ExecStopPost=; the motor is
  // still on; then the safe-off. Returns the milliseconds from the kill to the safe state.
  double kill_then_safe_off(pid_t child, int enable_on_level) {
    ::usleep(20'000);  // a few cycles
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    EXPECT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the child ended otherwise: " << status;
    // The danger: nothing turned the motor off.
    EXPECT_EQ(pwm("duty_cycle"), "40000") << "duty 0.5 + 0.3 N m · 1/N m, left by the dead process";
    EXPECT_EQ(pwm("enable"), "1");
    EXPECT_TRUE(line(kEnable).output);
    EXPECT_EQ(line(kEnable).level, enable_on_level) << "a released output keeps driving the motor's enable";
    EXPECT_EQ(line(kEnable).holder_pid, 0) << "the kernel freed the dead process's lines";
    const std::vector<std::string> errors = safe_off(p_);
    const auto t1 = std::chrono::steady_clock::now();
    for (const auto& e : errors) ADD_FAILURE() << "safe_off: " << e;
    return std::chrono::duration<double, std::milli>(t1 - t0).count();
  }

  fs::path root_;
  HardwareParams p_;
  std::string motor_ = "/cubed.safeofftest." + std::to_string(::getpid()) + ".motor";
};

TEST_F(SafeOff, AfterKillMinus9TheMotorStaysOnUntilTheSafeOffTurnsItOff) {
  const pid_t child = start_motor_child(false);
  const double ms = kill_then_safe_off(child, 1);
  EXPECT_EQ(line(kEnable).level, 0) << "enable inactive: low on an active-high line";
  EXPECT_EQ(line(kEnable).bias, fake::Bias::pull_down) << "the default enable_bias, with the request";
  EXPECT_EQ(pwm("duty_cycle"), "0");
  EXPECT_EQ(pwm("enable"), "0");
  EXPECT_TRUE(line(kBrake).output);
  EXPECT_EQ(line(kBrake).level, 0) << "brake_safe released";
  std::printf("kill -9 of the motor-on child -> reaped -> safe-off state: %.2f ms (libgpiod %d double)\n", ms,
              fake::kApi);
  EXPECT_LT(ms, 2000.0);
}

TEST_F(SafeOff, ActiveLowEnableAndAnEngagedSafeBrakeAreDrivenToTheirLevels) {
  p_.enable_active_low = true;
  p_.enable_bias = GpioBias::pull_up;
  p_.brake_safe_engaged = true;
  const pid_t child = start_motor_child(false);
  const double ms = kill_then_safe_off(child, 0);
  EXPECT_EQ(line(kEnable).level, 1) << "enable inactive: high on an active-low line";
  EXPECT_EQ(line(kEnable).bias, fake::Bias::pull_up);
  EXPECT_EQ(line(kBrake).level, 1) << "brake_safe engaged: active on an active-high line";
  EXPECT_EQ(pwm("duty_cycle"), "0");
  EXPECT_EQ(pwm("enable"), "0");
  std::printf("kill -9 -> safe-off state (active-low enable, brake engaged): %.2f ms\n", ms);
  EXPECT_LT(ms, 2000.0);
}

TEST_F(SafeOff, ALiveHolderKeepsItsLinesWhichIsWhyTheSafeOffRunsAfterTheExit) {
  const pid_t child = start_motor_child(true);
  std::vector<std::string> errors = safe_off(p_);
  ASSERT_EQ(errors.size(), 2U) << "the enable and the brake are still held";
  EXPECT_NE(errors[0].find("gpiochip0:17"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("busy"), std::string::npos) << errors[0];
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(line(kBrake).level, 1) << "the dead child left its brake engaged";
  errors = safe_off(p_);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(line(kBrake).level, 0) << "released, its safe state";
}

TEST_F(SafeOff, AFailedDeviceIsNamedAndTheOthersAreStillDone) {
  {
    const std::unique_ptr<HardwareActuator> a = open();
    ASSERT_TRUE(a->apply({true, 0.3, false}, Mode::balance, FaultReason::none, 1));
  }
  // Left on as a dead process would leave it (the destructor above turned it off).
  std::ofstream(root_ / "pwmchip0" / "pwm1" / "duty_cycle") << "40000\n";
  std::ofstream(root_ / "pwmchip0" / "pwm1" / "enable") << "1\n";
  p_.enable_chip = "/dev/gpiochip9";
  std::vector<std::string> done;
  const std::vector<std::string> errors = safe_off(p_, &done);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_NE(errors[0].find("/dev/gpiochip9"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("No such file"), std::string::npos) << errors[0];
  // The driver may still be enabled: the PWM goes to the 0 N m set value and stays on, not to
  // duty 0 (full reverse on a driver whose set value is the duty, 0..100 % = -max..+max).
  EXPECT_EQ(pwm("duty_cycle"), "25000") << "duty_at_zero 0.5 of the period the channel has";
  EXPECT_EQ(pwm("enable"), "1");
  ASSERT_EQ(done.size(), 3U) << "duty, enable and brake reported done";
  EXPECT_NE(done[0].find("0 N m"), std::string::npos) << done[0];
  // A channel whose period was never set cannot be enabled: the configured period first.
  std::ofstream(root_ / "pwmchip0" / "pwm1" / "period") << "0\n";
  EXPECT_TRUE(safe_off(p_).size() == 1U);
  EXPECT_EQ(pwm("period"), "50000");
  EXPECT_EQ(pwm("duty_cycle"), "25000");

  p_.enable_chip = "gpiochip0";
  p_.pwm_channel = 7;  // not exported
  const std::vector<std::string> pwm_errors = safe_off(p_);
  ASSERT_EQ(pwm_errors.size(), 2U) << pwm_errors.front();
  EXPECT_NE(pwm_errors[0].find("pwmchip0/pwm7/duty_cycle"), std::string::npos) << pwm_errors[0];
  EXPECT_NE(pwm_errors[1].find("pwmchip0/pwm7/enable"), std::string::npos) << pwm_errors[1];
  EXPECT_EQ(line(kEnable).level, 0);
}

TEST_F(SafeOff, TheHeartbeatTogglesOncePerCycle) {
  const std::unique_ptr<HardwareActuator> a = open(true);
  std::vector<int> levels;
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(a->apply({i > 2, 0.1, false}, Mode::balance, FaultReason::none, i));
    levels.push_back(line(kHeartbeat).level);
  }
  EXPECT_EQ(levels, (std::vector<int>{1, 0, 1, 0, 1, 0})) << "one edge per apply, motor on or off";
}


TEST_F(SafeOff, TheHeartbeatStopsWhenTheOutputsCannotBeWritten) {
  const std::unique_ptr<HardwareActuator> a = open(true);
  ASSERT_TRUE(a->apply({true, 0.1, false}, Mode::balance, FaultReason::none, 1));
  const int before = line(kHeartbeat).level;
  // Every later PWM write comes out short ("25000\n" is 6 bytes): as a driver refusing writes.
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGXFSZ, &ignore, &old);
  rlimit saved{};
  ::getrlimit(RLIMIT_FSIZE, &saved);
  rlimit small = saved;
  small.rlim_cur = 3;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const bool on = a->apply({true, 0.2, false}, Mode::balance, FaultReason::none, 2);
  const int after_on = line(kHeartbeat).level;
  a->disable(FaultReason::actuator_error, 3);  // the loop's answer to a false apply
  const int after_off = line(kHeartbeat).level;
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::sigaction(SIGXFSZ, &old, nullptr);
  EXPECT_FALSE(on) << "a short write is a failed write";
  EXPECT_EQ(after_on, before) << "no edge for a cycle whose torque was not set: the monostable must time out";
  EXPECT_EQ(after_off, before) << "nor for a motor-off that could not be written";
  ASSERT_TRUE(a->apply({false, 0.0, false}, Mode::idle, FaultReason::none, 4));
  EXPECT_NE(line(kHeartbeat).level, before) << "edges again once the writes go through";
}

// brake_safe is the brake of every motor-off, not only of the exit: idle, a fault, a stop.
// Only the jump-up's brake phase (motor off, out.brake set) engages it whatever brake_safe says.
TEST_F(SafeOff, EveryMotorOffOfTheRunningBalancerPutsTheBrakeAtBrakeSafe) {
  p_.brake_safe_engaged = true;
  {
    const std::unique_ptr<HardwareActuator> a = open();
    struct Cycle {
      MotorOutput out;
      Mode mode;
      int brake_level;
    };
    const Cycle cycles[] = {
        {{}, Mode::idle, 1},                  {{}, Mode::idle, 1},
        {{true, 0.2, false}, Mode::balance, 0},  // running: released
        {{}, Mode::fault, 1},                 {{}, Mode::fault, 1},
        {{true, 0.2, false}, Mode::spin_up, 0}, {{false, 0.0, true}, Mode::brake, 1},
        {{true, 0.1, false}, Mode::balance, 0}, {{}, Mode::idle, 1},
    };
    int n = 0;
    for (const Cycle& c : cycles) {
      ASSERT_TRUE(a->apply(c.out, c.mode, FaultReason::none, ++n));
      EXPECT_EQ(line(kBrake).level, c.brake_level) << "cycle " << n << ", mode " << static_cast<int>(c.mode);
      EXPECT_EQ(a->brake_applied(c.out), c.brake_level == 1) << "what monitors are shown, cycle " << n;
    }
    ASSERT_TRUE(a->apply({true, 0.1, false}, Mode::balance, FaultReason::none, ++n));
    a->disable(FaultReason::tilt_limit, ++n);
    EXPECT_EQ(line(kBrake).level, 1) << "disable()";
  }
  EXPECT_EQ(line(kBrake).level, 1) << "released at brake_safe on destruction";

  p_.brake_safe_engaged = false;
  const std::unique_ptr<HardwareActuator> a = open();
  ASSERT_TRUE(a->apply({}, Mode::idle, FaultReason::none, 1));
  EXPECT_EQ(line(kBrake).level, 0) << "brake_safe released: idle releases it";
  ASSERT_TRUE(a->apply({false, 0.0, true}, Mode::brake, FaultReason::none, 2));
  EXPECT_EQ(line(kBrake).level, 1) << "the jump-up's brake phase engages it";
  ASSERT_TRUE(a->apply({}, Mode::fault, FaultReason::jump_failed, 3));
  EXPECT_EQ(line(kBrake).level, 0);
}

// The command `cube-balancer --safe-off` runs (main.cpp calls exactly this), after a kill -9,
// with the config an operator broke while the balancer ran: the PWM and the lines it names
// still end off.
class SafeOffCommand : public SafeOff {
 protected:
  std::string actuator_tables() const {
    return "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\npwm_chip = \"" + p_.pwm_chip +
           "\"\npwm_channel = 1\nenable_chip = \"gpiochip0\"\nenable_line = 17\nbrake_chip = \"gpiochip0\"\n"
           "brake_line = 27\nwheel_speed_path = \"" + p_.wheel_speed_path + "\"\n";
  }
  // The child on, killed; then the command with this config. Returns its exit status.
  int kill_then_command(const std::string& config_text) {
    const pid_t child = start_motor_child(false);
    ::usleep(10'000);
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
    EXPECT_EQ(line(kEnable).level, 1) << "left on by the dead child";
    EXPECT_EQ(pwm("enable"), "1");
    const fs::path cfg = root_ / "balancer.toml";
    std::ofstream(cfg) << config_text;
    said_.clear();
    return safe_off_command(cfg.string(), [this](const std::string& l) { said_ += l + "\n"; });
  }
  void expect_off() const {
    EXPECT_EQ(line(kEnable).level, 0) << said_;
    EXPECT_EQ(holder(kEnable), 0) << "released after the request";
    EXPECT_EQ(pwm("duty_cycle"), "0") << said_;
    EXPECT_EQ(pwm("enable"), "0") << said_;
    EXPECT_EQ(line(kBrake).level, 0) << said_;
    EXPECT_NE(said_.find("motor off"), std::string::npos) << said_;
  }
  int holder(unsigned offset) const { return line(offset).holder_pid; }
  std::string said_;
};

TEST_F(SafeOffCommand, AGainOutOfRangeDoesNotStopIt) {
  EXPECT_EQ(kill_then_command("[gains]\nk_phi = 5000.0\n" + actuator_tables()), 0) << said_;
  expect_off();
}

TEST_F(SafeOffCommand, ASyntaxErrorDoesNotStopIt) {
  EXPECT_EQ(kill_then_command("[gains]\nk_phi = = -12\n[limits\n" + actuator_tables()), 0) << said_;
  expect_off();
  EXPECT_NE(said_.find("line 2 ignored"), std::string::npos) << said_;
  EXPECT_NE(said_.find("line 3 ignored"), std::string::npos) << said_;
}

TEST_F(SafeOffCommand, AKeyItCannotReadIsNamedAndTheRestStillDone) {
  std::string text = actuator_tables();
  text.replace(text.find("brake_line = 27"), 15, "brake_line = 2700");
  EXPECT_EQ(kill_then_command(text), 0) << said_;
  EXPECT_NE(said_.find("actuator.hardware.brake_line = 2700: expected an integer line offset in [0, 1023]; using 1"),
            std::string::npos)
      << said_;
  EXPECT_EQ(line(kEnable).level, 0);
  EXPECT_EQ(pwm("enable"), "0");
  EXPECT_TRUE(line(1).output) << "the default brake line driven";
}

}  // namespace
}  // namespace cubed::balancer
