// The operator's path with the real binaries: cube-balancer beside the real cubed on the
// simulated cube (config/sim.toml: lying on its face, only the balancer moves it), signals in
// the order an operator sends them. A stop sent before cubed is up cancels the start sent
// before it; SIGHUP (the terminal closed) turns the motor off and exits; the memory is locked;
// --wait-s takes only finite seconds in range.
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "spawned_chain.hpp"

namespace cubed::test {
namespace {

constexpr uint32_t kIdle = 0, kBalance = 3, kFault = 4;  // balancer::Mode values

// The value of a "Key:" line of /proc/<pid>/status ("" if absent).
std::string proc_status(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + ":", 0) == 0) return line.substr(key.size() + 1);
  return {};
}

// The balancer says it waits for cubed's segment once its signal handlers are installed. (Not
// SigCgt of /proc/<pid>/status: under qemu-user the emulator catches every signal from its
// start, long before the program's handlers exist.)
bool wait_until_waiting(const std::string& log) {
  for (int i = 0; i < 3000; ++i) {  // up to 30 s: qemu starts it slowly
    if (slurp(log).find("waiting up to") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

long vm_lck_kib(pid_t pid) {
  const std::string v = proc_status(pid, "VmLck");
  return v.empty() ? -1 : std::stol(v);
}

template <class T>
std::optional<shm::ChannelReader<T>> open_when_there(const std::string& name, pid_t writer) {
  for (int i = 0; i < 3000; ++i) {  // up to 30 s: a loaded machine starts cubed slowly
    try {
      return shm::ChannelReader<T>::open(name);
    } catch (const shm::SegmentError&) {
      if (::waitpid(writer, nullptr, WNOHANG) == writer) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  return std::nullopt;
}

std::vector<std::string> cubed_argv(const std::string& shm) {
  std::vector<std::string> a{CUBED_EXE, "--config", source_dir() + "/config/sim.toml", "--shm", shm};
  if (::getuid() != 0) a.emplace_back("--allow-non-rt");
  return a;
}

// SIGUSR1 then SIGUSR2 while the balancer waits for cubed's segment, then cubed comes up: the
// stop wins, the wheel is never enabled (neither commanded nor on cubed's driver), the mode
// stays idle, through cubed's first valid samples and well past the 5 s a start waits for
// one. A start sent after that still spins the wheel up.
TEST(OperatorBinaries, AStopSentBeforeCubedIsUpCancelsTheStartSentBeforeIt) {
  const std::string shm = "/cubed.opstop." + std::to_string(::getpid());
  const std::string log = work_dir() + "/op_stop_balancer.log";
  const std::string cubed_log = work_dir() + "/op_stop_cubed.log";
  const pid_t balancer =
      spawn({CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm, "--wait-s", "30"}, log);
  ASSERT_TRUE(wait_until_waiting(log)) << slurp(log);
  ::kill(balancer, SIGUSR1);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(balancer, SIGUSR2);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const pid_t cubed = spawn(cubed_argv(shm), cubed_log);

  auto controller = open_when_there<shm::ControllerStatus>(shm + ".controller", balancer);
  auto motor = open_when_there<shm::MotorReport>(shm + ".motor", cubed);
  std::optional<shm::SegmentReader> state;
  try {
    state.emplace(shm::SegmentReader::open(shm));
  } catch (const shm::SegmentError&) {
  }
  bool enabled = false, driver_enabled = false, left_idle = false;
  uint64_t valid_samples = 0, last_valid_seq = 0, statuses = 0;
  int64_t first_status_ns = 0;
  shm::ControllerStatus st{};
  if (controller && motor && state) {
    // The balancer's own clock: from its first cycle, past the start's 5 s wait for a sample.
    const int64_t give_up_ns = shm::monotonic_ns() + 30'000'000'000;
    while (shm::monotonic_ns() < give_up_ns) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      shm::MotorReport r{};
      if (motor->read(r) == shm::ReadResult::ok) driver_enabled = driver_enabled || (r.flags & shm::kReportMotorEnabled);
      shm::State s{};
      if (state->read_state(s) == shm::ReadResult::ok && (s.status & shm::kValid) && s.sample_seq != last_valid_seq) {
        ++valid_samples;
        last_valid_seq = s.sample_seq;
      }
      if (controller->read(st) != shm::ReadResult::ok || st.seq == 0) continue;
      ++statuses;
      if (first_status_ns == 0) first_status_ns = st.time_ns;
      enabled = enabled || (st.flags & shm::kControllerMotorEnabled);
      left_idle = left_idle || st.mode != kIdle;
      if (st.time_ns - first_status_ns > 6'500'000'000 && valid_samples >= 200) break;
    }
  }
  const std::string stopped_reason = st.reason_text;
  // The start after the stop: acted on, the wheel spins up.
  bool started = false;
  ::kill(balancer, SIGUSR1);
  for (int i = 0; controller && i < 5000 && !started; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    shm::ControllerStatus now{};
    if (controller->read(now) == shm::ReadResult::ok) started = (now.flags & shm::kControllerMotorEnabled) != 0;
  }
  ::kill(balancer, SIGTERM);
  const int balancer_exit = wait_exit_within(balancer, 5);
  ::kill(cubed, SIGTERM);
  EXPECT_EQ(wait_exit_within(cubed, 5), 0) << slurp(cubed_log);

  ASSERT_TRUE(controller && motor && state) << "the chain did not come up\n" << slurp(log) << slurp(cubed_log);
  ASSERT_GE(valid_samples, 200u) << "cubed never published valid samples\n" << slurp(cubed_log);
  EXPECT_FALSE(enabled) << "the balancer enabled the motor after start-then-stop\n" << slurp(log);
  EXPECT_FALSE(driver_enabled) << "cubed's motor driver was enabled after start-then-stop\n" << slurp(log);
  EXPECT_FALSE(left_idle) << "the mode left idle after start-then-stop (last: " << st.mode_text << ", "
                          << stopped_reason << ")\n" << slurp(log);
  EXPECT_EQ(stopped_reason, "stopped");
  EXPECT_GT(statuses, 0u);
  EXPECT_TRUE(started) << "a start sent after the stop was not acted on\n" << slurp(log);
  EXPECT_EQ(balancer_exit, 0) << slurp(log);
}

// Jumped up and balancing, the memory locked, then SIGHUP (its terminal closed, outside
// systemd): the motor goes off through the guard, the last command says so, exit 0.
TEST(OperatorBinaries, SighupWhileBalancingTurnsTheMotorOffAndExits) {
  const std::string shm = "/cubed.ophup." + std::to_string(::getpid());
  const std::string log = work_dir() + "/op_hup_balancer.log";
  const std::string cubed_log = work_dir() + "/op_hup_cubed.log";
  const pid_t cubed = spawn(cubed_argv(shm), cubed_log);
  auto motor = open_when_there<shm::MotorReport>(shm + ".motor", cubed);
  const pid_t balancer = spawn(
      {CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm, "--auto-start"}, log);
  // As systemd/cube-balancer.service runs it; best effort where not permitted.
  const sched_param fifo70{70};
  (void)::sched_setscheduler(balancer, SCHED_FIFO, &fifo70);
  auto controller = open_when_there<shm::ControllerStatus>(shm + ".controller", balancer);
  auto command = open_when_there<shm::MotorCommand>(shm + ".command", balancer);
  bool balancing = false;
  int starts = 1;
  shm::ControllerStatus st{};
  for (int i = 0; controller && i < 20000 && !balancing; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (controller->read(st) != shm::ReadResult::ok) continue;
    balancing = st.mode == kBalance && (st.flags & shm::kControllerMotorEnabled) != 0;
    if (st.mode == kFault && starts < 3) {  // a jump starved on a loaded machine: again
      ::kill(balancer, SIGUSR1);
      ++starts;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  const long locked_kib = vm_lck_kib(balancer);
  ::kill(balancer, SIGHUP);
  const int balancer_exit = wait_exit_within(balancer, 5);
  shm::MotorCommand last{};
  const bool read_last = command && command->read(last) == shm::ReadResult::ok;
  shm::ControllerStatus final_status{};
  if (controller) (void)controller->read(final_status);
  ::kill(cubed, SIGTERM);
  EXPECT_EQ(wait_exit_within(cubed, 5), 0) << slurp(cubed_log);
  if (balancer_exit != 0) {  // killed: it left these behind
    shm::detail::remove_channel(shm + ".command");
    shm::detail::remove_channel(shm + ".controller");
  }

  ASSERT_TRUE(motor && controller && command) << "the chain did not come up\n" << slurp(log) << slurp(cubed_log);
  ASSERT_TRUE(balancing) << "never balanced (" << starts << " starts); last mode " << st.mode_text << ", "
                         << st.reason_text << "\n" << slurp(log);
  EXPECT_EQ(balancer_exit, 0) << "SIGHUP must end the balancer through its motor-off guard\n" << slurp(log);
  ASSERT_TRUE(read_last);
  EXPECT_EQ(last.flags & shm::kMotorEnable, 0u) << "the last command left the motor enabled";
  EXPECT_EQ(last.torque_nm, 0.0);
  EXPECT_EQ(final_status.flags & shm::kControllerMotorEnabled, 0u);
  EXPECT_NE(slurp(log).find("motor off (last mode idle, reason: stopped)"), std::string::npos) << slurp(log);
  if (::getuid() == 0) {
    EXPECT_GT(locked_kib, 0) << "running as root, the balancer's memory is not locked (mlockall)\n" << slurp(log);
  }
}

// Where locking would starve later mappings (a finite RLIMIT_MEMLOCK, here a user's usual
// 8 MiB, without CAP_IPC_LOCK), the balancer does not lock, says so, and runs: its threads
// and channels are mapped, the loop cycles, SIGTERM ends it.
TEST(OperatorBinaries, WithoutThePrivilegeToLockMemoryTheBalancerWarnsAndRuns) {
  if (::access("/usr/bin/setpriv", X_OK) != 0 || ::access("/usr/bin/prlimit", X_OK) != 0)
    GTEST_SKIP() << "needs setpriv and prlimit (util-linux)";
  const std::string shm = "/cubed.opnolock." + std::to_string(::getpid());
  const std::string log = work_dir() + "/op_nolock_balancer.log";
  const std::string cubed_log = work_dir() + "/op_nolock_cubed.log";
  const pid_t cubed = spawn(cubed_argv(shm), cubed_log);
  auto motor = open_when_there<shm::MotorReport>(shm + ".motor", cubed);
  std::vector<std::string> argv;
  if (::getuid() == 0)  // root holds CAP_IPC_LOCK: drop it (a user has none to drop)
    argv = {"/usr/bin/setpriv", "--bounding-set", "-ipc_lock", "--inh-caps", "-ipc_lock"};
  for (const std::string& a : {std::string("/usr/bin/prlimit"), std::string("--memlock=8388608:8388608"),
                               std::string(CUBE_BALANCER_EXE), std::string("--config"),
                               source_dir() + "/config/balancer.toml", std::string("--shm"), shm})
    argv.push_back(a);
  const pid_t balancer = spawn(argv, log);
  auto controller = open_when_there<shm::ControllerStatus>(shm + ".controller", balancer);
  shm::ControllerStatus st{};
  for (int i = 0; controller && i < 5000 && st.seq < 100; ++i) {  // 100 cycles
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    (void)controller->read(st);
  }
  const long locked_kib = vm_lck_kib(balancer);
  ::kill(balancer, SIGTERM);
  EXPECT_EQ(wait_exit_within(balancer, 5), 0) << slurp(log);
  ::kill(cubed, SIGTERM);
  EXPECT_EQ(wait_exit_within(cubed, 5), 0) << slurp(cubed_log);
  ASSERT_TRUE(motor && controller) << slurp(log) << slurp(cubed_log);
  const std::string out = slurp(log);
  EXPECT_NE(out.find("memory not locked: RLIMIT_MEMLOCK is 8192 KiB and CAP_IPC_LOCK is missing"), std::string::npos)
      << out;
  EXPECT_GE(st.seq, 100u) << "the loop did not run unlocked\n" << out;
  EXPECT_EQ(locked_kib, 0);
}

// `systemctl stop` (SIGTERM), or the terminal closing (SIGHUP), while the balancer still waits
// for cubed: an orderly stop, exit 0, not "the segment is missing" and exit 1 (a failed unit).
TEST(OperatorBinaries, ASignalToExitWhileWaitingForCubedIsAnOrderlyStop) {
  for (int sig : {SIGTERM, SIGHUP}) {
    const std::string log = work_dir() + "/op_wait_stop.log";
    const std::string shm = "/cubed.opwaitstop." + std::to_string(::getpid());
    const pid_t balancer = spawn(
        {CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm, "--wait-s", "30"}, log);
    ASSERT_TRUE(wait_until_waiting(log)) << slurp(log);
    ::kill(balancer, sig);
    EXPECT_EQ(wait_exit_within(balancer, 5), 0) << "signal " << sig << "\n" << slurp(log);
    EXPECT_NE(slurp(log).find("stopped while waiting for cubed's state segment"), std::string::npos) << slurp(log);
  }
}

// --wait-s (the one option of seconds): a finite number in [0, 86400], else exit 2 naming it.
TEST(OperatorBinaries, WaitSecondsMustBeFiniteAndInRange) {
  const std::string log = work_dir() + "/op_wait.log";
  const std::string shm = "/cubed.opwait." + std::to_string(::getpid());
  for (const char* bad : {"inf", "-inf", "nan", "-1", "1e300", "86401", "ten"}) {
    for (const char* flag : {"--wait-s", "--wait"}) {
      const int status = wait_exit_within(spawn({CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml",
                                                 "--shm", shm, std::string(flag) + "=" + bad}, log),
                                          5);
      EXPECT_EQ(status, 2) << flag << " " << bad << ":\n" << slurp(log);
      EXPECT_NE(slurp(log).find("--wait"), std::string::npos) << slurp(log);
      EXPECT_NE(slurp(log).find("expected a finite number of seconds in [0, 86400], got " + std::string(bad)),
                std::string::npos)
          << flag << " " << bad << ":\n" << slurp(log);
    }
  }
  // In range: accepted (no cubed, so the segment is missing at once).
  EXPECT_EQ(wait_exit_within(spawn({CUBE_BALANCER_EXE, "--config", source_dir() + "/config/balancer.toml", "--shm", shm,
                                    "--wait-s", "0"}, log), 5), 1)
      << slurp(log);
}

TEST(OperatorBinaries, HelpStatesTheSignalPolicies) {
  const std::string log = work_dir() + "/op_help.log";
  ASSERT_EQ(wait_exit_within(spawn({CUBE_BALANCER_EXE, "--help"}, log), 5), 0) << slurp(log);
  const std::string help = slurp(log);
  for (const char* must : {"A stop always wins", "SIGHUP", "SIGPIPE is ignored", "mlockall"})
    EXPECT_NE(help.find(must), std::string::npos) << "--help lacks \"" << must << "\":\n" << help;
}

}  // namespace
}  // namespace cubed::test
