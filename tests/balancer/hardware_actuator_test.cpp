// The hardware actuator against a fake sysfs tree in a temporary directory (the PWM chip path
// and the speed attribute are configurable), and its GPIO lines where /dev/gpiochip* exists;
// the motor report it publishes for cubed, read back through a ChannelReader; a speed reading
// that stops changing under torque, through the mode machine's own checks; the loader's
// [actuator.hardware] rules and the safe-off's lenient reading of them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/segment_error.hpp>

#include "balancer_config.hpp"
#include "files.hpp"
#include "config/config_error.hpp"
#include "gpio_output.hpp"
#include "hardware_actuator.hpp"
#include "mode_machine.hpp"

namespace cubed::test {
namespace {

namespace fs = std::filesystem;

class FakeSysfs : public ::testing::Test {
 protected:
  FakeSysfs() : root_(fs::temp_directory_path() / ("balancer_sysfs." + std::to_string(::getpid()))) {
    fs::remove_all(root_);
    fs::create_directories(root_ / "pwmchip0" / "pwm1");
    for (const char* f : {"period", "duty_cycle", "enable"}) std::ofstream(root_ / "pwmchip0" / "pwm1" / f) << "0\n";
    std::ofstream(root_ / "speed") << "-1234\n";
    params_.pwm_chip = (root_ / "pwmchip0").string();
    params_.pwm_channel = 1;
    params_.pwm_period_ns = 50'000;
    params_.duty_at_zero = 0.5;
    params_.duty_per_nm = 1.0;
    params_.wheel_speed_path = (root_ / "speed").string();
    params_.wheel_speed_scale = 0.1;
  }
  ~FakeSysfs() override { fs::remove_all(root_); }
  std::string pwm(const char* f) const { return first_line(root_ / "pwmchip0" / "pwm1" / f); }
  balancer::HardwareActuator make() const { return {params_, nullptr, nullptr, 0.4, motor_, 5'000'000}; }
  // The error make() refuses with; a failure saying `why` if it makes an actuator.
  std::string refusal(const char* why) const {
    try {
      balancer::HardwareActuator a = make();
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    ADD_FAILURE() << why;
    return {};
  }
  shm::MotorReport report() const {
    auto r = shm::ChannelReader<shm::MotorReport>::open(motor_);
    shm::MotorReport m{};
    EXPECT_EQ(r.read(m), shm::ReadResult::ok);
    return m;
  }

  fs::path root_;
  balancer::HardwareParams params_;
  std::string motor_ = "/cubed.hwtest." + std::to_string(::getpid()) + ".motor";
};

TEST_F(FakeSysfs, SetsThePeriodAndANeutralDutyAtStart) {
  balancer::HardwareActuator a = make();
  EXPECT_EQ(pwm("period"), "50000");
  EXPECT_EQ(pwm("duty_cycle"), "25000");  // 50 % = 0 N m
  EXPECT_EQ(pwm("enable"), "1");
}

TEST_F(FakeSysfs, TorqueMapsToDutyAndIsClampedAtTheLimit) {
  balancer::HardwareActuator a = make();
  const int64_t now = shm::monotonic_ns();
  ASSERT_TRUE(a.apply({true, 0.2, false}, balancer::Mode::balance, balancer::FaultReason::none, now));
  EXPECT_EQ(pwm("duty_cycle"), "35000");  // 0.5 + 0.2 -> 70 %
  ASSERT_TRUE(a.apply({true, -3.0, false}, balancer::Mode::balance, balancer::FaultReason::none, now));
  EXPECT_EQ(pwm("duty_cycle"), "5000");  // clamped to -0.4 N m -> 10 %
  ASSERT_TRUE(a.apply({false, 0.3, false}, balancer::Mode::fault, balancer::FaultReason::tilt_limit, now));
  EXPECT_EQ(pwm("duty_cycle"), "25000") << "a disabled motor must get the neutral set value";
}

// A non-finite torque (a control law gone NaN or inf) is never written: the motor goes off at
// the neutral set value, reported off, and apply() fails so that the loop faults.
TEST_F(FakeSysfs, ANonFiniteTorqueTurnsTheMotorOffAndFails) {
  balancer::HardwareActuator a = make();
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    ASSERT_TRUE(a.apply({true, 0.2, false}, balancer::Mode::balance, balancer::FaultReason::none, 1));
    ASSERT_EQ(pwm("duty_cycle"), "35000");
    EXPECT_FALSE(a.apply({true, bad, false}, balancer::Mode::balance, balancer::FaultReason::none, 2)) << bad;
    EXPECT_EQ(pwm("duty_cycle"), "25000") << bad << ": the 0 N m set value, not the last torque";
    const shm::MotorReport r = report();
    EXPECT_EQ(r.flags & shm::kReportMotorEnabled, 0U) << bad;
    EXPECT_EQ(r.applied_torque_nm, 0.0) << bad;
  }
}

TEST_F(FakeSysfs, ReadsTheWheelSpeedAttributeEachTime) {
  balancer::HardwareActuator a = make();
  const balancer::WheelReading w = a.wheel_speed(42);
  ASSERT_TRUE(w.ok);
  EXPECT_DOUBLE_EQ(w.speed_rad_s, -123.4);
  EXPECT_EQ(w.time_ns, 42);
  std::ofstream(root_ / "speed") << "500\n";
  EXPECT_DOUBLE_EQ(a.wheel_speed(43).speed_rad_s, 50.0);
  std::ofstream(root_ / "speed") << "garbage\n";
  EXPECT_FALSE(a.wheel_speed(44).ok) << "an unparsable speed must not read as a speed";
}

TEST_F(FakeSysfs, DestructionLeavesThePwmNeutralAndOff) {
  {
    balancer::HardwareActuator a = make();
    ASSERT_TRUE(a.apply({true, 0.3, false}, balancer::Mode::balance, balancer::FaultReason::none, 1));
  }
  EXPECT_EQ(pwm("duty_cycle"), "25000");
  EXPECT_EQ(pwm("enable"), "0");
}

TEST_F(FakeSysfs, AFailedOpenLeavesThePwmDisabled) {
  // As a dead balancer left it; the period attribute cannot be opened.
  std::ofstream(root_ / "pwmchip0" / "pwm1" / "duty_cycle") << "40000\n";
  std::ofstream(root_ / "pwmchip0" / "pwm1" / "enable") << "1\n";
  fs::remove(root_ / "pwmchip0" / "pwm1" / "period");
  EXPECT_THROW((void)make(), std::runtime_error);
  EXPECT_EQ(pwm("enable"), "0") << "the PWM a failed start found on must not stay on";
}

TEST_F(FakeSysfs, ThePolarityIsSetWhileThePwmIsOff) {
  std::ofstream(root_ / "pwmchip0" / "pwm1" / "polarity") << "inversed\n";
  {
    balancer::HardwareActuator a = make();
    EXPECT_EQ(pwm("polarity"), "normal") << "inversed, +0.2 N m (70 %) would drive the wheel at 30 %: -0.2 N m";
    ASSERT_TRUE(a.apply({true, 0.2, false}, balancer::Mode::balance, balancer::FaultReason::none, 1));
    EXPECT_EQ(pwm("duty_cycle"), "35000");
  }
  params_.pwm_polarity = balancer::PwmPolarity::inversed;
  {
    balancer::HardwareActuator a = make();
    EXPECT_EQ(pwm("polarity"), "inversed") << "as configured";
  }
  fs::remove(root_ / "pwmchip0" / "pwm1" / "polarity");
  const std::string refused = refusal("a channel without polarity support was taken as inversed");
  EXPECT_NE(refused.find("pwmchip0/pwm1/polarity"), std::string::npos) << refused;
  EXPECT_NE(refused.find("pwm_polarity"), std::string::npos) << refused;
  EXPECT_EQ(pwm("enable"), "0");
  params_.pwm_polarity = balancer::PwmPolarity::normal;
  balancer::HardwareActuator a = make();  // no polarity attribute: normal is what it does
  EXPECT_EQ(pwm("enable"), "1");
}

TEST_F(FakeSysfs, AMissingChannelIsAClearError) {
  params_.pwm_channel = 7;
  const std::string refused = refusal("opened a PWM channel that does not exist");
  EXPECT_NE(refused.find("pwmchip0/pwm7/enable"), std::string::npos) << refused;
  EXPECT_NE(refused.find("exported"), std::string::npos) << refused;
}

TEST_F(FakeSysfs, PublishesWhatItMeasuredAndSetAsTheMotorReport) {
  balancer::HardwareActuator a = make();
  auto reader = shm::ChannelReader<shm::MotorReport>::open(motor_);
  EXPECT_TRUE(reader.mapped_read_only());
  shm::MotorReport r{};
  ASSERT_EQ(reader.read(r), shm::ReadResult::ok);
  EXPECT_EQ(r.seq, 1U) << "the driver powers up off, and says so";
  EXPECT_EQ(r.flags, 0U);
  EXPECT_EQ(r.applied_torque_nm, 0.0);

  const int64_t measured = shm::monotonic_ns();
  ASSERT_TRUE(a.wheel_speed(measured).ok);
  ASSERT_TRUE(a.apply({true, 0.2, false}, balancer::Mode::balance, balancer::FaultReason::none, measured + 1000));
  ASSERT_EQ(reader.read(r), shm::ReadResult::ok);
  EXPECT_EQ(r.seq, 2U);
  EXPECT_EQ(r.time_ns, measured) << "the report's time is when the wheel speed was measured";
  EXPECT_DOUBLE_EQ(r.wheel_speed_rad_s, -123.4);
  EXPECT_DOUBLE_EQ(r.applied_torque_nm, 0.2);
  EXPECT_EQ(r.flags, shm::kReportMotorEnabled);
  EXPECT_EQ(r.watchdog, static_cast<uint32_t>(shm::DriverWatchdog::ok));
  EXPECT_EQ(r.command_seq, 0U);

  ASSERT_TRUE(a.apply({true, -3.0, false}, balancer::Mode::balance, balancer::FaultReason::none, measured + 2000));
  ASSERT_EQ(reader.read(r), shm::ReadResult::ok);
  EXPECT_DOUBLE_EQ(r.applied_torque_nm, -0.4) << "the clamped torque actually set, not the command";

  ASSERT_TRUE(a.apply({false, 0.3, true}, balancer::Mode::brake, balancer::FaultReason::none, measured + 3000));
  ASSERT_EQ(reader.read(r), shm::ReadResult::ok);
  EXPECT_EQ(r.applied_torque_nm, 0.0) << "disabled: 0 N m applied";
  EXPECT_EQ(r.flags, shm::kReportBrakeOn);

  ASSERT_TRUE(a.apply({true, 0.1, false}, balancer::Mode::balance, balancer::FaultReason::none, measured + 4000));
  a.disable(balancer::FaultReason::tilt_limit, measured + 5000);
  ASSERT_EQ(reader.read(r), shm::ReadResult::ok);
  EXPECT_EQ(r.seq, 6U);
  EXPECT_EQ(r.flags, 0U) << "disable() publishes the motor off";
  EXPECT_EQ(r.applied_torque_nm, 0.0);
}

TEST_F(FakeSysfs, AFailedSpeedReadLetsTheReportAgeInsteadOfLookingFresh) {
  balancer::HardwareActuator a = make();
  ASSERT_TRUE(a.wheel_speed(1'000).ok);
  std::ofstream(root_ / "speed") << "garbage\n";
  ASSERT_FALSE(a.wheel_speed(2'000).ok);
  ASSERT_TRUE(a.apply({true, 0.1, false}, balancer::Mode::balance, balancer::FaultReason::none, 2'000));
  const shm::MotorReport r = report();
  EXPECT_EQ(r.time_ns, 1'000) << "the last good measurement's time, not the failed read's";
  EXPECT_DOUBLE_EQ(r.wheel_speed_rad_s, -123.4);
}

TEST_F(FakeSysfs, TheReportChannelIsOneWritersAndGoesAwayWithIt) {
  {
    balancer::HardwareActuator a = make();
    try {
      balancer::HardwareActuator second = make();
      FAIL() << "a second writer of the motor channel was allowed";
    } catch (const shm::SegmentError& e) {
      EXPECT_NE(std::string(e.what()).find(motor_), std::string::npos) << e.what();
    }
    auto reader = shm::ChannelReader<shm::MotorReport>::open(motor_);
    ASSERT_TRUE(a.apply({true, 0.3, false}, balancer::Mode::balance, balancer::FaultReason::none, 1));
    EXPECT_EQ(reader.writer_state(), shm::WriterState::running);
  }
  EXPECT_THROW((void)shm::ChannelReader<shm::MotorReport>::open(motor_), shm::SegmentError)
      << "the channel must be unlinked with its writer";
}

TEST_F(FakeSysfs, OnDestructionTheLastReportIsMotorOffAndTheChannelStopped) {
  std::optional<shm::ChannelReader<shm::MotorReport>> reader;
  {
    balancer::HardwareActuator a = make();
    reader.emplace(shm::ChannelReader<shm::MotorReport>::open(motor_));
    ASSERT_TRUE(a.apply({true, 0.3, false}, balancer::Mode::balance, balancer::FaultReason::none, 1));
  }
  shm::MotorReport r{};
  ASSERT_EQ(reader->read(r), shm::ReadResult::ok);
  EXPECT_EQ(r.flags, 0U);
  EXPECT_EQ(r.applied_torque_nm, 0.0);
  EXPECT_EQ(reader->writer_state(), shm::WriterState::stopped);
}

// A speed source that stops updating (a driver's attribute frozen, an ADC stuck): while torque
// is applied the wheel's speed must change, so a reading unchanged for wheel_speed_stuck_cycles
// torqued cycles is stale, and the balancer's own wheel check turns the motor off.
class StuckSpeed : public FakeSysfs {
 protected:
  static constexpr int64_t kPeriod = 5'000'000;

  // One cycle of the balancer's loop over this actuator, on a synthetic clock.
  balancer::MotorOutput cycle(balancer::HardwareActuator& a, balancer::ModeMachine& m, double phi,
                              balancer::Request request = balancer::Request::none) {
    ++n_;
    const int64_t now = n_ * kPeriod;
    balancer::Observation obs;
    obs.now_ns = now;
    obs.period_ns = kPeriod;
    obs.fresh = true;
    obs.state.sample_seq = static_cast<uint64_t>(n_);
    obs.state.publish_time_ns = now;
    obs.state.status = shm::kValid;
    obs.state.phi = phi;
    obs.wheel = a.wheel_speed(now);
    const balancer::MotorOutput out = m.step(obs, request);
    EXPECT_TRUE(a.apply(out, m.mode(), m.reason(), now));
    return out;
  }
  void set_speed(int64_t raw) { std::ofstream(root_ / "speed") << raw << "\n"; }

  int64_t n_ = 0;
  balancer::BalancerConfig config_;
};

TEST_F(StuckSpeed, AReadingFrozenUnderTorqueFaultsTheMotorOffWithinTheBound) {
  params_.wheel_speed_scale = 1.0;
  const uint32_t stuck = params_.wheel_speed_stuck_cycles;
  balancer::HardwareActuator a = make();
  balancer::ModeMachine m(config_);
  // Upright at 0.03 rad: the LQR commands ~0.33 N m, well above wheel_speed_stuck_torque_nm.
  set_speed(0);
  balancer::MotorOutput out = cycle(a, m, 0.03, balancer::Request::start);
  ASSERT_EQ(m.mode(), balancer::Mode::balance);
  ASSERT_GT(std::abs(out.torque_nm), params_.wheel_speed_stuck_torque_nm);
  for (int i = 1; i <= 30; ++i) {
    set_speed(i);  // the wheel speeds up, the reading follows
    cycle(a, m, 0.03);
  }
  ASSERT_EQ(m.mode(), balancer::Mode::balance) << balancer::to_string(m.reason());
  const shm::MotorReport last_fresh = report();
  // The reading freezes at 30 while the torque goes on.
  int off_after = 0;
  for (int i = 1; i <= 100 && m.mode() == balancer::Mode::balance; ++i) {
    cycle(a, m, 0.03);
    off_after = i;
  }
  ASSERT_EQ(m.mode(), balancer::Mode::fault) << "a frozen speed under torque passed as fresh for 100 cycles";
  EXPECT_EQ(m.reason(), balancer::FaultReason::wheel_report_stale);
  EXPECT_GE(off_after, static_cast<int>(stuck)) << "faulted before wheel_speed_stuck_cycles";
  EXPECT_LE(off_after, static_cast<int>(stuck) + 2) << "the bound: N cycles, then the 2-period age check";
  EXPECT_EQ(pwm("duty_cycle"), "25000") << "motor off: neutral set value";
  const shm::MotorReport r = report();
  EXPECT_EQ(r.flags & shm::kReportMotorEnabled, 0U);
  EXPECT_EQ(r.time_ns, last_fresh.time_ns) << "the report ages from the reading's last change";
  // Motor off, reading still frozen: it stays stale, and a start is refused by the same check.
  for (int i = 0; i < 5; ++i) cycle(a, m, 0.03);
  EXPECT_EQ(report().time_ns, last_fresh.time_ns) << "stale until the reading changes";
  cycle(a, m, 0.03, balancer::Request::start);
  EXPECT_EQ(m.mode(), balancer::Mode::fault);
  EXPECT_EQ(m.reason(), balancer::FaultReason::wheel_report_stale);
  set_speed(29);  // the source lives again
  cycle(a, m, 0.03, balancer::Request::start);
  EXPECT_EQ(m.mode(), balancer::Mode::balance) << balancer::to_string(m.reason());
}

TEST_F(StuckSpeed, AWheelAtRestWithoutTorqueStaysFresh) {
  balancer::HardwareActuator a = make();
  balancer::ModeMachine m(config_);
  set_speed(0);
  // Upright and still, wheel at rest: the LQR commands exactly 0 N m.
  cycle(a, m, 0.0, balancer::Request::start);
  ASSERT_EQ(m.mode(), balancer::Mode::balance);
  for (int i = 0; i < 200; ++i) {
    const balancer::MotorOutput out = cycle(a, m, 0.0);
    ASSERT_EQ(m.mode(), balancer::Mode::balance) << "cycle " << i << ": " << balancer::to_string(m.reason());
    ASSERT_LT(std::abs(out.torque_nm), params_.wheel_speed_stuck_torque_nm);
  }
  EXPECT_EQ(report().time_ns, n_ * kPeriod) << "the report is as fresh as the last read";
  // Torque below the threshold between torqued cycles restarts the count: no false alarm from
  // a reading that merely sat still while little torque was applied.
  for (int i = 0; i < 100; ++i) {
    cycle(a, m, (i % 4 == 0) ? 0.03 : 0.0);
    ASSERT_EQ(m.mode(), balancer::Mode::balance) << "cycle " << i;
  }
}

std::string config_error(const std::string& hardware_keys) {
  try {
    (void)balancer::parse_balancer_config("[actuator.hardware]\n" + hardware_keys, "hw.toml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(HardwareConfig, TheEnableIsPulledOffByDefaultAndTheNewKeysHaveSafeDefaults) {
  const balancer::BalancerConfig c = balancer::parse_balancer_config("", "empty.toml");
  EXPECT_EQ(c.hardware.enable_bias, balancer::GpioBias::pull_down);
  EXPECT_EQ(c.hardware.brake_bias, balancer::GpioBias::as_is);
  EXPECT_FALSE(c.hardware.brake_safe_engaged) << "brake_safe released by default";
  EXPECT_EQ(c.hardware.heartbeat_line, -1) << "no heartbeat by default";
  const balancer::BalancerConfig d = balancer::parse_balancer_config(
      "[actuator.hardware]\nenable_active_low = true\nenable_bias = \"pull-up\"\nbrake_safe = \"engaged\"\n"
      "brake_bias = \"pull-up\"\nheartbeat_chip = \"gpiochip0\"\nheartbeat_line = 22\n",
      "ok.toml");
  EXPECT_EQ(d.hardware.enable_bias, balancer::GpioBias::pull_up);
  EXPECT_TRUE(d.hardware.brake_safe_engaged);
  EXPECT_EQ(d.hardware.heartbeat_line, 22);
  EXPECT_EQ(config_error("enable_active_low = true\nenable_bias = \"as-is\"\n"), "") << "an external resistor";
}

TEST(HardwareConfig, APullThatWouldActivateAReleasedLineIsRefusedNamingTheKeys) {
  const std::string low = config_error("enable_active_low = true\n");
  EXPECT_NE(low.find("hw.toml"), std::string::npos) << low;
  EXPECT_NE(low.find("actuator.hardware.enable_bias"), std::string::npos) << low;
  EXPECT_NE(low.find("enable_active_low = true"), std::string::npos) << low;
  EXPECT_NE(low.find("expected \"pull-up\""), std::string::npos) << low;
  const std::string high = config_error("enable_bias = \"pull-up\"\n");
  EXPECT_NE(high.find("expected \"pull-down\""), std::string::npos) << high;
  EXPECT_NE(high.find("enable_active_low = false"), std::string::npos) << high;
  const std::string brake = config_error("brake_safe = \"engaged\"\nbrake_bias = \"pull-down\"\n");
  EXPECT_NE(brake.find("actuator.hardware.brake_bias"), std::string::npos) << brake;
  EXPECT_NE(brake.find("expected \"pull-up\""), std::string::npos) << brake;
  const std::string word = config_error("enable_bias = \"down\"\n");
  EXPECT_NE(word.find("expected \"pull-down\" or \"pull-up\" or \"disabled\" or \"as-is\""), std::string::npos)
      << word;
  EXPECT_NE(config_error("heartbeat_line = -2\n").find("heartbeat_line"), std::string::npos);
  EXPECT_NE(config_error("brake_safe = \"on\"\n").find("expected \"released\" or \"engaged\""), std::string::npos);
}

std::string config_error_in(const std::string& text) {
  try {
    (void)balancer::parse_balancer_config(text, "hw.toml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(HardwareConfig, TheDutyRangeMustHoldTheTorqueRange) {
  const std::string hw = "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\nwheel_speed_path = \"/s\"\n";
  EXPECT_EQ(config_error_in(hw), "") << "0.5 ± 1 · 0.4 fits";
  const std::string wide = config_error_in(hw + "duty_per_nm = 2.0\n");
  EXPECT_NE(wide.find("actuator.hardware.duty_per_nm = 2"), std::string::npos) << wide;
  EXPECT_NE(wide.find("[-0.3, 1.3]"), std::string::npos) << wide;
  EXPECT_NE(config_error_in(hw + "duty_at_zero = 0.2\n").find("duty_per_nm"), std::string::npos);
  EXPECT_EQ(config_error_in("[actuator.hardware]\nduty_per_nm = 2.0\n"), "") << "not checked for the simulator";
  const std::string stuck = config_error_in(hw + "wheel_speed_stuck_torque_nm = 0.4\n");
  EXPECT_NE(stuck.find("expected less than limits.max_torque_nm = 0.4"), std::string::npos) << stuck;
  EXPECT_NE(config_error("wheel_speed_stuck_cycles = 1\n").find("in [2, 1000]"), std::string::npos);
  EXPECT_NE(config_error("pwm_polarity = \"inverted\"\n").find("expected \"normal\" or \"inversed\""),
            std::string::npos);
  const balancer::BalancerConfig d = balancer::parse_balancer_config("", "empty.toml");
  EXPECT_EQ(d.hardware.pwm_polarity, balancer::PwmPolarity::normal);
  EXPECT_EQ(d.hardware.wheel_speed_stuck_cycles, 10U);
}

// --safe-off's reading: only [actuator] and the safe-off's keys, each on its own.
TEST(SafeOffConfig, TheRestOfTheFileIsNotLookedAt) {
  const balancer::SafeOffConfig c = balancer::parse_safe_off_config(
      "[gains]\nk_phi = 5000.0\n[limits]\nmax_torque_nm = -1\nbogus = 1\n[actuator]\nkind = \"hardware\"\n"
      "[actuator.hardware]\npwm_chip = \"/x/pwmchip3\"\npwm_channel = 2\nenable_line = 17\nduty_per_nm = 99\n",
      "b.toml");
  EXPECT_TRUE(c.hardware);
  EXPECT_EQ(c.params.pwm_chip, "/x/pwmchip3");
  EXPECT_EQ(c.params.pwm_channel, 2U);
  EXPECT_EQ(c.params.enable_line, 17U);
  EXPECT_TRUE(c.problems.empty()) << c.problems.front();
}

TEST(SafeOffConfig, AnUnreadableKeyGetsItsDefaultAndIsNamed) {
  const balancer::SafeOffConfig c = balancer::parse_safe_off_config(
      "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\nenable_line = \"seventeen\"\nbrake_line = 27\n"
      "brake_safe = \"on\"\n",
      "b.toml");
  ASSERT_EQ(c.problems.size(), 2U);
  EXPECT_EQ(c.problems[0],
            "b.toml:4:1: actuator.hardware.enable_line = \"seventeen\": expected an integer line offset in [0, 1023]; "
            "using 0");
  EXPECT_NE(c.problems[1].find("actuator.hardware.brake_safe = \"on\""), std::string::npos) << c.problems[1];
  EXPECT_NE(c.problems[1].find("using \"released\""), std::string::npos) << c.problems[1];
  EXPECT_EQ(c.params.enable_line, 0U);
  EXPECT_EQ(c.params.brake_line, 27U);
  EXPECT_FALSE(c.params.brake_safe_engaged);
}

TEST(SafeOffConfig, SyntaxErrorsDropTheirLinesOnly) {
  const balancer::SafeOffConfig c = balancer::parse_safe_off_config(
      "[gains]\nk_phi = -12.0.4\n[actuator]\nkind = \"hardware\"\n[actuator.hardware]\npwm_channel = 2\n"
      "enable_line = 17 17\nbrake_line = 27\n",
      "b.toml");
  ASSERT_EQ(c.problems.size(), 2U);
  EXPECT_NE(c.problems[0].find("b.toml:2:"), std::string::npos) << c.problems[0];
  EXPECT_NE(c.problems[0].find("line 2 ignored"), std::string::npos) << c.problems[0];
  EXPECT_NE(c.problems[1].find("line 7 ignored"), std::string::npos) << c.problems[1];
  EXPECT_TRUE(c.hardware);
  EXPECT_EQ(c.params.pwm_channel, 2U);
  EXPECT_EQ(c.params.enable_line, 0U) << "its line dropped: the default";
  EXPECT_EQ(c.params.brake_line, 27U);
}

TEST(SafeOffConfig, WhatCannotBeReadIsTakenAsTheCube) {
  // kind left out of a file read whole: the loader's default, the simulator.
  EXPECT_FALSE(balancer::parse_safe_off_config("[gains]\nk_phi = 5000.0\n", "b.toml").hardware);
  EXPECT_FALSE(balancer::parse_safe_off_config("[actuator]\nkind = \"simulator\"\n", "b.toml").hardware);
  // The line that said which is gone, or says it wrongly: the cube's motor may be there.
  const balancer::SafeOffConfig dropped =
      balancer::parse_safe_off_config("[actuator]\nkind = \"hardware\n", "b.toml");
  EXPECT_TRUE(dropped.hardware);
  ASSERT_EQ(dropped.problems.size(), 2U);
  EXPECT_NE(dropped.problems[1].find("taken as \"hardware\""), std::string::npos) << dropped.problems[1];
  EXPECT_TRUE(balancer::parse_safe_off_config("[actuator]\nkind = \"hardwar\"\n", "b.toml").hardware);
  EXPECT_TRUE(balancer::parse_safe_off_config("actuator = 3\n", "b.toml").hardware) << "[actuator] unreadable";
  // Nothing readable at all: every default, as the cube.
  const balancer::SafeOffConfig none = balancer::read_safe_off_config("/nonexistent/balancer.toml");
  EXPECT_TRUE(none.hardware);
  ASSERT_EQ(none.problems.size(), 1U);
  EXPECT_NE(none.problems[0].find("/nonexistent/balancer.toml"), std::string::npos) << none.problems[0];
  EXPECT_NE(none.problems[0].find("every key at its default"), std::string::npos) << none.problems[0];
  EXPECT_EQ(none.params.pwm_chip, balancer::HardwareParams{}.pwm_chip);
  // Dropping lines has a bound (32): a file of nothing but bad lines is given up on.
  std::string bad_lines;
  for (int i = 0; i < 40; ++i) bad_lines += "= =\n";
  const balancer::SafeOffConfig garbage = balancer::parse_safe_off_config(bad_lines, "b.toml");
  EXPECT_TRUE(garbage.hardware);
  EXPECT_EQ(garbage.problems.size(), 34U) << "32 lines ignored, the 33rd given up on, the defaults said";
  EXPECT_NE(garbage.problems.back().find("every key at its default"), std::string::npos) << garbage.problems.back();
}

TEST(SafeOffConfig, APullTowardsTheActiveLevelBecomesThePullTowardsTheSafeOne) {
  const balancer::SafeOffConfig c = balancer::parse_safe_off_config(
      "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\nenable_active_low = true\nbrake_safe = \"engaged\"\n"
      "brake_bias = \"up\"\n",
      "b.toml");
  EXPECT_EQ(c.params.enable_bias, balancer::GpioBias::pull_up) << "active-low: pulled high is off";
  EXPECT_EQ(c.params.brake_bias, balancer::GpioBias::pull_up) << "engaged, active-high: pulled high";
  ASSERT_EQ(c.problems.size(), 2U);
  EXPECT_NE(c.problems[0].find("brake_bias"), std::string::npos) << c.problems[0];
  EXPECT_NE(c.problems[1].find("actuator.hardware.enable_bias = \"pull-down\" would pull the line active: "
                               "using \"pull-up\""),
            std::string::npos)
      << c.problems[1];
}

TEST(GpioLines, EnableAndBrakeLinesOnARealChip) {
  if (!fs::exists("/dev/gpiochip0")) GTEST_SKIP() << "no /dev/gpiochip0 on this machine";
  balancer::GpioOutput line("/dev/gpiochip0", 0, false, "cube-balancer-test");
  EXPECT_TRUE(line.set(true));
  EXPECT_TRUE(line.set(false));
}

TEST(GpioLines, AMissingChipIsAClearError) {
  try {
    balancer::GpioOutput line("/dev/gpiochip-does-not-exist", 0, false, "cube-balancer brake");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/gpiochip-does-not-exist"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cube-balancer brake"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cubed::test
