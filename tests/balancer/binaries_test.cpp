// The real binaries: `cube-balancer` beside the real `cubed` on the simulated cube. Its config
// checks, a second instance refused, the commands reaching cubed's simulated motor driver, and
// the driver's watchdog turning the motor off when the balancer is killed with -9.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/names.hpp>
#include <cubed/shm/segment_error.hpp>

#include "spawned_chain.hpp"

namespace cubed::test {
namespace {

// sim.toml with the external scenario (the cube lies on its face; only the balancer moves it).
std::string external_sim_config() {
  return sim_config_with("scenario", "scenario = \"external:-45\"", "sim_external.toml");
}

template <class T>
shm::ChannelReader<T> open_when_there(const std::string& name) {
  for (int i = 0;; ++i) {
    try {
      return shm::ChannelReader<T>::open(name);
    } catch (const shm::SegmentError&) {
      if (i > 500) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

TEST(Binaries, ShippedConfigPassesCheckConfigAndABadOneNamesTheKey) {
  const std::string bad = work_dir() + "/bad_balancer.toml";
  std::ofstream(bad) << "[limits]\nmax_torque_nm = 9\n";
  const std::string log = work_dir() + "/check.log";
  EXPECT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--check-config", source_dir() + "/config/balancer.toml"}, log)), 0)
      << slurp(log);
  EXPECT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--check-config", bad}, log)), 2);
  EXPECT_NE(slurp(log).find("bad_balancer.toml:2:1: limits.max_torque_nm = 9: expected a number of N m in (0, 5]"),
            std::string::npos)
      << slurp(log);
}

// A configuration path that is not a TOML file (/dev/zero, a FIFO nobody writes, a directory,
// a file beyond 1 MiB) is refused at once by cubed, cube-balancer and cube-bridge, --config and
// --check-config alike:
// exit 2 with the file named, no hang, no std::bad_alloc.
TEST(Binaries, AConfigPathThatIsNotARegularFileIsRefusedAtOnce) {
  const std::string fifo = work_dir() + "/config.fifo." + std::to_string(::getpid());
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string huge = work_dir() + "/huge.toml";
  std::ofstream(huge) << "# " << std::string(2 << 20, 'x') << "\n";
  const std::string log = work_dir() + "/notafile.log";
  struct Case {
    std::string path, what;
  };
  for (const Case& c : {Case{"/dev/zero", "is a character device, expected a regular TOML file"},
                        Case{fifo, "is a FIFO, expected a regular TOML file"},
                        Case{work_dir(), "is a directory, expected a regular TOML file"},
                        Case{huge, "expected at most 1048576 (1 MiB)"}}) {
    for (const char* exe : {CUBED_EXE, CUBE_BALANCER_EXE, CUBE_BRIDGE_EXE}) {
      for (const char* option : {"--config", "--check-config"}) {
        const int64_t t0 = shm::monotonic_ns();
        const int status = wait_exit_within(spawn({exe, option, c.path}, log), 5);
        EXPECT_EQ(status, 2) << exe << " " << option << " " << c.path << ":\n" << slurp(log);
        EXPECT_LT(shm::monotonic_ns() - t0, 2'000'000'000) << exe << " " << option << " " << c.path;
        EXPECT_NE(slurp(log).find(c.path + ": "), std::string::npos) << slurp(log);
        EXPECT_NE(slurp(log).find(c.what), std::string::npos) << exe << " " << option << ":\n" << slurp(log);
      }
    }
  }
  ::unlink(fifo.c_str());
  ::unlink(huge.c_str());
}

// A segment name whose derived channel names (or the writer's lock file) would not fit in
// NAME_MAX is a configuration error at start-up, naming the key: not a follower absent for ever.
TEST(Binaries, ASegmentNameTooLongForItsDerivedNamesIsAConfigurationError) {
  const std::string longest = "/" + std::string(shm::kMaxNameChars, 'n');
  const std::string log = work_dir() + "/longname.log";
  EXPECT_EQ(wait_exit_within(spawn({CUBED_EXE, "--config", source_dir() + "/config/sim.toml", "--shm", longest}, log), 5), 2)
      << slurp(log);
  EXPECT_NE(slurp(log).find("shm.name = \"" + longest + ".motor\" (" + std::to_string(longest.size() + 6) +
                            " characters, derived as shm.name + \".motor\")"),
            std::string::npos)
      << slurp(log);
  EXPECT_EQ(wait_exit_within(spawn({CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm",
                                    longest}, log), 5), 2)
      << slurp(log);
  EXPECT_NE(slurp(log).find("channels.state = \"" + longest + ".command\""), std::string::npos) << slurp(log);
}

TEST(Binaries, IdentifyIsDocumentedInHelpAndItsConfigIsChecked) {
  const std::string log = work_dir() + "/help.log";
  ASSERT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--help"}, log)), 0) << slurp(log);
  const std::string help = slurp(log);
  for (const char* must : {"--identify", "cubestat --record FILE", "cubeid fit --in FILE", "THE CUBE WILL FALL",
                           "fall_deg", "duration_s"})
    EXPECT_NE(help.find(must), std::string::npos) << "--help lacks \"" << must << "\":\n" << help;
  const std::string bad = work_dir() + "/bad_identify.toml";
  std::ofstream(bad) << "[limits]\nmax_balance_phi_deg = 10\n[identify]\nfall_deg = 10\n";
  EXPECT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--check-config", bad}, log)), 2);
  EXPECT_NE(slurp(log).find("bad_identify.toml:4:1: identify.fall_deg = 10: expected less than "
                            "limits.max_balance_phi_deg = 10"),
            std::string::npos)
      << slurp(log);
}

// The unit's ExecStopPost=: no cubed, no state segment, no motor channel needed. This binary
// links the real libgpiod (balancer_safe_off_test drives the lines through the double): here
// the chip is missing, so the error path shows, with the PWM still turned off.
TEST(Binaries, SafeOffNeedsNoCubedAndNamesWhatItCouldNotWrite) {
  const std::string log = work_dir() + "/safe_off.log";
  const std::string shm = "/cubed.safeoffbin." + std::to_string(::getpid());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--safe-off", "--shm", shm, "--config",
                             source_dir() + "/config/balancer.toml"}, log)), 0)
      << slurp(log);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0)
      << "it must not wait for cubed's segment (--wait is 10 s)";
  EXPECT_NE(slurp(log).find("nothing to drive"), std::string::npos) << slurp(log);
  EXPECT_THROW((void)shm::ChannelReader<shm::MotorReport>::open(shm + ".motor"), shm::SegmentError);
  EXPECT_THROW((void)shm::ChannelReader<shm::MotorReport>::open(shm + ".command"), shm::SegmentError);

  const std::string dir = work_dir() + "/safe_off_sysfs";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/pwmchip0/pwm0");
  std::ofstream(dir + "/pwmchip0/pwm0/duty_cycle") << "40000\n";
  std::ofstream(dir + "/pwmchip0/pwm0/enable") << "1\n";
  const std::string cfg = work_dir() + "/safe_off_hw.toml";
  std::ofstream(cfg) << "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\npwm_chip = \"" << dir
                     << "/pwmchip0\"\nenable_chip = \"/dev/gpiochip-none\"\nbrake_chip = \"/dev/gpiochip-none\"\n"
                     << "wheel_speed_path = \"" << dir << "/speed\"\n";
  EXPECT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--safe-off", "--config", cfg}, log)), 1) << slurp(log);
  const std::string out = slurp(log);
  EXPECT_NE(out.find("cube-balancer safe-off enable: cannot open GPIO chip by path /dev/gpiochip-none"),
            std::string::npos) << out;
  EXPECT_NE(out.find("cube-balancer safe-off brake"), std::string::npos) << out;
  // One pwrite at offset 0, as sysfs takes it: a regular file keeps the old tail, so the
  // value is the first line.
  // The enable line's state unknown: the PWM at the 0 N m set value (duty_at_zero 0.5 of the
  // default 50000 ns period), left on.
  EXPECT_EQ(first_line(dir + "/pwmchip0/pwm0/duty_cycle"), "25000") << out;
  EXPECT_EQ(first_line(dir + "/pwmchip0/pwm0/enable"), "1") << out;

  // A key the loader refuses does not stop the safe-off: it is named, and the safe value used.
  std::ofstream(cfg) << "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\nenable_active_low = true\n"
                     << "enable_chip = \"/dev/gpiochip-none\"\nbrake_chip = \"/dev/gpiochip-none\"\npwm_chip = \"" << dir
                     << "/pwmchip0\"\n";
  EXPECT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--safe-off", "--config", cfg}, log)), 1) << slurp(log);
  EXPECT_NE(slurp(log).find("actuator.hardware.enable_bias = \"pull-down\" would pull the line active: using "
                            "\"pull-up\""),
            std::string::npos)
      << slurp(log);
}

TEST(Binaries, HelpTellsWhatTurnsTheMotorOffOnTheCube) {
  const std::string log = work_dir() + "/help_safe_off.log";
  ASSERT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--help"}, log)), 0) << slurp(log);
  const std::string help = slurp(log);
  for (const char* must : {"--safe-off", "ExecStopPost=", "WatchdogSec=", "heartbeat"})
    EXPECT_NE(help.find(must), std::string::npos) << "--help lacks \"" << must << "\":\n" << help;
}

TEST(Binaries, BesideCubedASecondBalancerIsRefusedAndKillMinus9TripsTheDriversWatchdog) {
  const std::string shm = "/cubed.balbin." + std::to_string(::getpid());
  const std::string cfg = source_dir() + "/config/balancer.toml";
  const pid_t cubed =
      spawn({CUBED_EXE, "--config", external_sim_config(), "--allow-non-rt", "--shm", shm}, work_dir() + "/cubed.log");
  const pid_t first = spawn({CUBE_BALANCER_EXE, "--config", cfg, "--shm", shm}, work_dir() + "/balancer1.log");
  auto motor = open_when_there<shm::MotorReport>(shm + ".motor");
  auto command = open_when_there<shm::MotorCommand>(shm + ".command");

  // The driver follows the balancer: commands fresh, the motor off (idle, no start given).
  shm::MotorReport r{};
  const int64_t until = shm::monotonic_ns() + 5'000'000'000;
  while (shm::monotonic_ns() < until) {
    if (motor.read(r) == shm::ReadResult::ok && r.seq != 0 && r.watchdog == static_cast<uint32_t>(shm::DriverWatchdog::ok))
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_NE(r.seq, 0u) << "cubed's motor driver never reported\n" << slurp(work_dir() + "/cubed.log");
  ASSERT_EQ(r.watchdog, static_cast<uint32_t>(shm::DriverWatchdog::ok))
      << "cubed's motor driver never followed the balancer's commands\n" << slurp(work_dir() + "/cubed.log");
  EXPECT_EQ(r.flags & shm::kReportMotorEnabled, 0u) << "motor on without a start command";

  const std::string log2 = work_dir() + "/balancer2.log";
  EXPECT_EQ(wait_exit(spawn({CUBE_BALANCER_EXE, "--config", cfg, "--shm", shm}, log2)), 1);
  EXPECT_NE(slurp(log2).find("already held by a live writer (pid " + std::to_string(first) + ")"), std::string::npos)
      << slurp(log2);

  // kill -9: no destructor runs; only the driver's watchdog can turn the motor off.
  ::kill(first, SIGKILL);
  const int64_t killed = shm::monotonic_ns();
  int64_t tripped = 0;
  int64_t prev_report_ns = 0, max_report_gap_ns = 0;
  while (shm::monotonic_ns() - killed < 1'000'000'000) {
    if (motor.read(r) != shm::ReadResult::ok) continue;
    if (prev_report_ns != 0 && r.time_ns > prev_report_ns)
      max_report_gap_ns = std::max(max_report_gap_ns, r.time_ns - prev_report_ns);
    prev_report_ns = r.time_ns;
    if ((r.flags & shm::kReportWatchdog) != 0) {
      tripped = shm::monotonic_ns();
      break;
    }
  }
  shm::MotorCommand last{};
  (void)command.read(last);
  EXPECT_EQ(wait_exit(first), 128 + SIGKILL);
  ::kill(cubed, SIGTERM);
  EXPECT_EQ(wait_exit(cubed), 0) << slurp(work_dir() + "/cubed.log");
  shm::detail::remove_channel(shm + ".command");  // kill -9 left them behind, as intended
  shm::detail::remove_channel(shm + ".controller");
  ASSERT_NE(tripped, 0) << "the driver's watchdog did not trip within 1 s of kill -9: report seq " << r.seq
                        << " watchdog " << r.watchdog << " flags " << r.flags << " command_seq " << r.command_seq
                        << ", last command seq " << last.seq << "\n" << slurp(work_dir() + "/cubed.log");
  std::printf("kill -9 of cube-balancer -> driver watchdog off: %.3f ms after the kill, %.3f ms after the last command "
              "(cubed's longest gap between driver updates meanwhile: %.3f ms)\n",
              static_cast<double>(tripped - killed) * 1e-6, static_cast<double>(r.time_ns - last.time_ns) * 1e-6,
              static_cast<double>(max_report_gap_ns) * 1e-6);
  EXPECT_EQ(r.watchdog, static_cast<uint32_t>(shm::DriverWatchdog::stale));
  EXPECT_EQ(r.flags & shm::kReportMotorEnabled, 0u);
  // The driver checks once per bus transfer (a period): 2 periods of age plus at most one period.
  EXPECT_LT(static_cast<double>(r.time_ns - last.time_ns) * 1e-6, 15.0 + 5.0);
}

// The unit's Type=notify and WatchdogSec= as the real binary sees them: NOTIFY_SOCKET (a
// datagram socket here) and WATCHDOG_USEC. READY=1 once the loop runs, then WATCHDOG=1 while
// it cycles (rt::SdWatchdog's own test covers a counter that stops), STOPPING=1 on SIGTERM.
TEST(Binaries, TheBalancerTellsSystemdItIsReadyAndPetsTheWatchdog) {
  const std::string shm = "/cubed.balnotify." + std::to_string(::getpid());
  const pid_t cubed = spawn({CUBED_EXE, "--config", external_sim_config(), "--allow-non-rt", "--shm", shm},
                            work_dir() + "/cubed_notify.log");
  const std::string sock = "/tmp/cubed_balancer_notify." + std::to_string(::getpid()) + ".sock";
  ::unlink(sock.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", sock.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  timeval tv{0, 50'000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setenv("NOTIFY_SOCKET", sock.c_str(), 1);  // the balancer's alone: cubed has started
  ::setenv("WATCHDOG_USEC", "400000", 1);
  const std::string log = work_dir() + "/balancer_notify.log";
  const pid_t balancer = spawn({CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm}, log);
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  std::vector<std::string> got;
  int pets = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  char buf[256];
  while (std::chrono::steady_clock::now() < until && pets < 3) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) continue;
    got.emplace_back(buf, static_cast<size_t>(n));
    pets += got.back() == "WATCHDOG=1" ? 1 : 0;
  }
  ::kill(balancer, SIGTERM);
  EXPECT_EQ(wait_exit(balancer), 0) << slurp(log);
  for (int i = 0; i < 20 && (got.empty() || got.back() != "STOPPING=1"); ++i) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n > 0) got.emplace_back(buf, static_cast<size_t>(n));
  }
  ::kill(cubed, SIGTERM);
  EXPECT_EQ(wait_exit(cubed), 0) << slurp(work_dir() + "/cubed_notify.log");
  ::close(fd);
  ::unlink(sock.c_str());
  ASSERT_FALSE(got.empty()) << "nothing on NOTIFY_SOCKET\n" << slurp(log);
  EXPECT_EQ(got.front(), "READY=1\nSTATUS=control loop running") << slurp(log);
  EXPECT_GE(pets, 3) << "WATCHDOG=1 every 0.2 s while the loop cycles; got " << got.size() << " messages";
  EXPECT_EQ(got.back(), "STOPPING=1");
}

}  // namespace
}  // namespace cubed::test
