// `cube-balancer --safe-off`, the shipped binary, as the unit's ExecStopPost= runs it after a
// crash that followed an operator's edit of balancer.toml: a value out of range in [gains], a
// TOML syntax error, a missing file. The safe-off reads only [actuator] and the keys of
// [actuator.hardware] it needs, each on its own, so it still drives the hardware the file
// names: here a fake sysfs PWM tree that the dead balancer left on (duty 40000 ns, enabled),
// and GPIO chips that do not exist (this binary links the real libgpiod; balancer_safe_off_test
// drives the lines through the double). The lines fail, named; with the enable line's state
// unknown the PWM is left at the 0 N m set value, enabled; exit 1.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "files.hpp"

namespace cubed::test {
namespace {

namespace fs = std::filesystem;

class SafeOffBinary : public ::testing::Test {
 protected:
  SafeOffBinary() : root_(fs::temp_directory_path() / ("balancer_safe_off_bin." + std::to_string(::getpid()))) {
    fs::remove_all(root_);
    fs::create_directories(pwm_);
    // As the dead balancer left them.
    std::ofstream(pwm_ / "period") << "50000\n";
    std::ofstream(pwm_ / "duty_cycle") << "40000\n";
    std::ofstream(pwm_ / "enable") << "1\n";
  }
  ~SafeOffBinary() override { fs::remove_all(root_); }

  // What [actuator] and [actuator.hardware] say on this cube.
  std::string actuator_tables() const {
    return "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\npwm_chip = \"" + (root_ / "pwmchip0").string() +
           "\"\npwm_channel = 1\nenable_chip = \"/dev/gpiochip-cubed-test-absent\"\nenable_line = 17\n"
           "brake_chip = \"/dev/gpiochip-cubed-test-absent\"\nbrake_line = 27\nwheel_speed_path = \"" +
           (root_ / "speed").string() + "\"\n";
  }

  // Runs the binary with the config; returns its exit status (128 + N: killed by signal N),
  // stderr in err_. closed_stderr: stdout and stderr are a pipe nobody reads any more (a
  // journal gone, `| head` that quit), so every write to them fails with EPIPE.
  int safe_off(const std::string& config_text, bool closed_stderr = false) {
    const fs::path cfg = root_ / "balancer.toml";
    std::ofstream(cfg) << config_text;
    const fs::path log = root_ / "safe_off.log";
    int dead_pipe[2] = {-1, -1};
    if (closed_stderr) {
      EXPECT_EQ(::pipe(dead_pipe), 0);
      ::close(dead_pipe[0]);
    }
    const pid_t pid = ::fork();
    if (pid == 0) {
      std::freopen(log.c_str(), "w", stdout);
      std::freopen(log.c_str(), "a", stderr);
      if (closed_stderr) {
        ::dup2(dead_pipe[1], STDOUT_FILENO);
        ::dup2(dead_pipe[1], STDERR_FILENO);
      }
      ::execl(CUBE_BALANCER_EXE, CUBE_BALANCER_EXE, "--safe-off", "--config", cfg.c_str(), nullptr);
      _exit(127);
    }
    if (closed_stderr) ::close(dead_pipe[1]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    err_ = slurp(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  // The enable line could not be driven: the PWM must not be left at the dead process's torque
  // nor at a duty of 0 (full reverse on a driver whose set value is the duty), but at 0 N m.
  void expect_pwm_at_zero_torque_and_lines_named() const {
    EXPECT_EQ(first_line(pwm_ / "duty_cycle"), "25000") << "duty_at_zero 0.5 of the 50000 ns period\n" << err_;
    EXPECT_EQ(first_line(pwm_ / "enable"), "1") << err_;
    EXPECT_NE(err_.find("cube-balancer safe-off enable: cannot open GPIO chip by path /dev/gpiochip-cubed-test-absent"),
              std::string::npos)
        << err_;
    EXPECT_NE(err_.find("cube-balancer safe-off brake"), std::string::npos) << err_;
  }

  fs::path root_;
  fs::path pwm_ = root_ / "pwmchip0" / "pwm1";
  std::string err_;
};

TEST_F(SafeOffBinary, AGainOutOfRangeDoesNotStopIt) {
  EXPECT_EQ(safe_off("[gains]\nk_phi = 5000.0\n" + actuator_tables()), 1)
      << "1: a device failed (the lines); 2 would mean it stopped at the gains\n" << err_;
  expect_pwm_at_zero_torque_and_lines_named();
  EXPECT_EQ(err_.find("k_phi"), std::string::npos) << "the gains are none of the safe-off's business\n" << err_;
}

TEST_F(SafeOffBinary, ASyntaxErrorDoesNotStopItAndItsLineIsNamed) {
  const std::string text = "[gains]\nk_phi = -12.0.4\n" + actuator_tables();
  EXPECT_EQ(safe_off(text), 1) << err_;
  expect_pwm_at_zero_torque_and_lines_named();
  EXPECT_NE(err_.find("balancer.toml:2:"), std::string::npos) << err_;
  EXPECT_NE(err_.find("line 2 ignored"), std::string::npos) << err_;
}

// Its first words (the line it ignored) go to a pipe nobody reads: a SIGPIPE must not end it
// before it has driven the hardware.
TEST_F(SafeOffBinary, AStderrNobodyReadsDoesNotStopIt) {
  EXPECT_EQ(safe_off("[gains]\nk_phi = -12.0.4\n" + actuator_tables(), true), 1)
      << "1: the lines failed (absent chips); 141 would be SIGPIPE";
  EXPECT_EQ(first_line(pwm_ / "duty_cycle"), "25000") << "the 0 N m set value";
  EXPECT_EQ(first_line(pwm_ / "enable"), "1");
}

TEST_F(SafeOffBinary, AKeyItCannotReadGetsItsDefaultAndIsNamed) {
  std::string text = actuator_tables();
  text.replace(text.find("pwm_channel = 1"), 15, "pwm_channel = \"one\"");
  // pwm0, the default, does not exist in the fake tree: its writes fail, named.
  EXPECT_EQ(safe_off(text), 1) << err_;
  EXPECT_NE(err_.find("actuator.hardware.pwm_channel = \"one\": expected an integer PWM channel in [0, 1023]; using 0"),
            std::string::npos)
      << err_;
  EXPECT_NE(err_.find("pwmchip0/pwm0/duty_cycle"), std::string::npos) << "the default channel tried\n" << err_;
}

TEST_F(SafeOffBinary, WithTheSimulatorThereIsNothingToDrive) {
  EXPECT_EQ(safe_off("[gains]\nk_phi = 5000.0\n[actuator]\nkind = \"simulator\"\n"), 0) << err_;
  EXPECT_NE(err_.find("nothing to drive"), std::string::npos) << err_;
  EXPECT_EQ(first_line(pwm_ / "duty_cycle"), "40000");
}

TEST_F(SafeOffBinary, HelpStatesThePolicies) {
  const fs::path log = root_ / "help.log";
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(log.c_str(), "w", stdout);
    ::execl(CUBE_BALANCER_EXE, CUBE_BALANCER_EXE, "--help", nullptr);
    _exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::string help = slurp(log);
  for (char& c : help)
    if (c == '\n') c = ' ';
  std::string flat;  // CLI11 indents continuation lines: collapse runs of spaces
  for (char c : help)
    if (c != ' ' || flat.empty() || flat.back() != ' ') flat += c;
  for (const char* must : {"reads only [actuator] kind and the [actuator.hardware] keys",
                           "falls back to its default", "syntax error", "exit status says whether every step worked",
                           "every motor-off (idle, a fault, a stop, the exit) puts the brake at [actuator.hardware] "
                           "brake_safe",
                           "wheel speed reading that has not changed for wheel_speed_stuck_cycles"})
    EXPECT_NE(flat.find(must), std::string::npos) << "--help lacks \"" << must << "\":\n" << flat;
}

}  // namespace
}  // namespace cubed::test
