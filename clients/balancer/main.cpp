// cube-balancer: the motor/brake controller of the balancing cube. Start-up order, and why:
//   1. configuration, validated whole (exit 2 before anything is opened);
//   2. the state segment of cubed, read-only (waits up to --wait-s for cubed to create it);
//   3. the actuator: on the simulated cube the command channel, whose flock refuses a second
//      balancer (exit 1), on the cube the PWM and GPIO lines; the motor is off from here on
//      and a guard turns it off on every way out of main;
//   4. the loop, until SIGTERM/SIGINT/SIGHUP/SIGQUIT (motor off, exit 0).
// Signal handlers and mlockall come right after 1: nothing is opened before them.
// --safe-off does none of that: it reads only what its steps need of the configuration, each key
// on its own (a bad edit elsewhere must not stop it), drives the hardware to its safe state and
// exits (safe_off.hpp).
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "cli/command_line.hpp"
#include "actuator.hpp"
#include "balancer_config.hpp"
#include "balancer_loop.hpp"
#include "config/config_error.hpp"
#include "make_actuator.hpp"
#include "rt/log_drain.hpp"
#include "rt/rt_setup.hpp"
#include "rt/sd_watchdog.hpp"
#include "safe_off.hpp"

namespace {

cubed::balancer::Requests g_requests;

// The longest sample period the balancer acts on: cubed's own limit (service.period_ms).
constexpr int64_t kMaxStatePeriodNs = 100'000'000;

// Release: the loop takes them with acquire, so a start stored before a stop is seen with it.
extern "C" void on_signal(int sig) {
  if (sig == SIGUSR1) g_requests.start.store(true, std::memory_order_release);
  else if (sig == SIGUSR2) g_requests.stop.store(true, std::memory_order_release);
  else g_requests.terminate.store(true, std::memory_order_release);
}

// Every signal an operator's session can send that would otherwise end the process without
// the motor-off guard: SIGHUP (the terminal closed) and SIGQUIT (Ctrl-\) end it like SIGTERM.
constexpr int kHandledSignals[] = {SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2};

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : kHandledSignals) sigaddset(&sa.sa_mask, sig);  // one handler at a time
  sa.sa_flags = SA_RESTART;
  for (int sig : kHandledSignals) sigaction(sig, &sa, nullptr);
}

void block_signals(bool block) {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : kHandledSignals) sigaddset(&set, sig);
  pthread_sigmask(block ? SIG_BLOCK : SIG_UNBLOCK, &set, nullptr);
}

void say(const std::string& line) { std::fprintf(stderr, "cube-balancer: %s\n", line.c_str()); }

// mlockall where it cannot starve later mappings: with a finite RLIMIT_MEMLOCK and without
// CAP_IPC_LOCK, MCL_FUTURE makes every mapping past the limit fail (the helper threads' stacks,
// the channels), so the memory is left unlocked, with a warning.
void lock_memory() {
  const cubed::rt::Privileges privileges = cubed::rt::read_privileges();
  if (!privileges.cap_ipc_lock() && privileges.memlock_soft_bytes != cubed::rt::Privileges::kUnlimited) {
    say(fmt::format("warning: memory not locked: RLIMIT_MEMLOCK is {} KiB and CAP_IPC_LOCK is missing (locking "
                    "would make later mappings fail); a page fault can delay a cycle by milliseconds. The unit "
                    "sets LimitMEMLOCK=infinity",
                    privileges.memlock_soft_bytes / 1024));
    return;
  }
  const cubed::rt::StepResult locked = cubed::rt::lock_memory(privileges);
  if (!locked.ok) say("warning: memory not locked: " + locked.step + ": " + locked.detail);
}

// --safe-off: 0 all done, 1 a device could not be written (each named; the others still done).
int run_safe_off(const std::string& config_path) { return cubed::balancer::safe_off_command(config_path, say); }

// Nothing if a signal to exit came while waiting (an orderly stop: the motor was never on).
std::optional<cubed::shm::SegmentReader> open_state(const std::string& name, double wait_s) {
  const int64_t until = cubed::shm::monotonic_ns() + static_cast<int64_t>(wait_s * 1e9);
  for (bool said = false;; said = true) {
    if (g_requests.terminate.load(std::memory_order_acquire)) return std::nullopt;
    try {
      return cubed::shm::SegmentReader::open(name);
    } catch (const cubed::shm::SegmentError&) {
      if (cubed::shm::monotonic_ns() >= until) throw;
      // Once: an operator who started the balancer first sees why it is idle; the signals'
      // handlers are installed by now (a start or a stop is kept for when cubed comes).
      if (!said) say(fmt::format("waiting up to {:g} s for cubed's state segment {}", wait_s, name));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  // A closed stdout or stderr (`cube-balancer | less`, quit; a journal gone) is a failed write,
  // not a death: before anything is said, so that the --safe-off still drives the hardware.
  signal(SIGPIPE, SIG_IGN);
  using namespace cubed;
  CLI::App app{
      "cube-balancer: jumps the cube up from a face and balances it on its edge.\n\n"
      "Reads cubed's state (phi, phi_dot) from the shared-memory segment [channels] state each\n"
      "time a new sample is published, and the wheel speed psi_dot from the motor driver, and\n"
      "commands the motor torque and the brake: u = -(k_phi*phi + k_phi_dot*phi_dot + k_wheel*psi_dot),\n"
      "LQR gains from [gains] (cube-balancer-lqr computes them), saturated at [limits].\n\n"
      "Modes: idle -> spin-up (wheel to [jump_up] wheel_speed_rad_s, cube pressed onto its face)\n"
      "-> brake (the wheel's momentum lifts the cube) -> balance (below catch_deg) ; fault.\n"
      "With --identify, the balancer runs the identification experiment ([identify]) while\n"
      "balancing: torque steps and free falls of a few degrees, for cubeid fit.\n"
      "Starting: SIGUSR1 (`systemctl kill -s USR1 cube-balancer`) or --auto-start. A start\n"
      "lying on a face jumps up; upright and still it balances; anything else is refused.\n"
      "A start given before cubed's first valid sample waits up to 5 s for one.\n"
      "SIGUSR2 turns the motor off (idle). SIGTERM, SIGINT, SIGHUP (the terminal closed) and\n"
      "SIGQUIT turn it off and exit 0. SIGPIPE is ignored. A stop always wins: SIGUSR2, or a\n"
      "signal to exit, cancels a start still waiting for a sample, and a start and a stop that\n"
      "arrive in the same cycle (e.g. both sent while waiting for cubed) are a stop; send the\n"
      "start again after it. A fault cancels a waiting start too.\n\n"
      "Safety: the motor is turned off, and stays off until the next start, when cubed is lost\n"
      "(no new sample within 2 periods and cubed stopped, exited or killed), a sample is not\n"
      "kValid, is implausible (kImplausible, non-finite, |phi_dot| > max_phi_dot_rad_s), |phi| leaves the\n"
      "mode's range, the wheel report is stale or beyond max_wheel_speed_rad_s, or a device\n"
      "write fails. Balancing, up to [limits] max_rejected_samples (default 2) samples in a row\n"
      "that are not valid or implausible are ridden through with the last command held (never\n"
      "acted on); one more faults. No sample within 2 periods but cubed alive: the sample is\n"
      "late, not lost; the last command is held up to [limits] max_late_periods (default 3)\n"
      "periods more, then the motor goes off (stale). The status (mode, reason, late samples,\n"
      "writer lost, longest gap) goes to <state>.controller every cycle: cubestat shows it.\n"
      "A second instance is refused (the command channel's flock).\n"
      "If this process dies (kill -9, a crash) or hangs: on the simulated cube the simulated\n"
      "driver's watchdog turns the motor off (commands older than 2 periods). On the cube\n"
      "nothing in the PWM or the GPIO lines does (they keep their last state): the unit's\n"
      "ExecStopPost= runs --safe-off after every exit, and WatchdogSec= kills a hung loop\n"
      "(WATCHDOG=1 is sent only while the loop's cycles advance). For a stopped Pi, see the\n"
      "heartbeat line in /usr/share/doc/cubed/clients/balancer/README.md.\n"
      "On the cube ([actuator] kind = \"hardware\"): every motor-off (idle, a fault, a stop, the\n"
      "exit) puts the brake at [actuator.hardware] brake_safe; only the jump-up's brake phase\n"
      "engages it whatever that says. A wheel speed reading that has not changed for\n"
      "wheel_speed_stuck_cycles (default 10) reads in a row, each after a cycle that applied at\n"
      "least wheel_speed_stuck_torque_nm (default 0.05 N m), is stale: the motor goes off, the\n"
      "motor report ages, until the reading changes; at rest or with less torque it stays fresh.\n"
      "The heartbeat line toggles only after a cycle whose writes all went through.\n\n"
      "Waiting: wait_for_new_sample on the state segment: spins 50 us, then sleeps in 100 us\n"
      "steps until the sample or the 2-period deadline; no other syscall per cycle on the\n"
      "simulator (the hardware actuator adds its pwrite/ioctl/pread). The memory is locked\n"
      "(mlockall) where that is permitted without a limit (LimitMEMLOCK=infinity or\n"
      "CAP_IPC_LOCK); otherwise a warning says it is not. SCHED_FIFO comes from the unit.\n\n"
      "Exit status: 0 after SIGTERM/SIGINT/SIGHUP/SIGQUIT (waiting for cubed too) or --cycles\n"
      "(--safe-off: all done); 1 the segment, a channel or a device failed (e.g. another\n"
      "balancer runs; --safe-off: a device could not be written); 2 usage or configuration error.",
      "cube-balancer"};
  std::string config_path = balancer::kDefaultConfigPath;
  std::string check_path;
  std::string shm_name;
  bool auto_start = false;
  bool identify = false;
  bool safe_off = false;
  uint64_t cycles = 0;
  double wait_s = 10.0;
  auto* config_opt = app.add_option("-c,--config", config_path, "Configuration file (TOML, see config/balancer.toml)")->capture_default_str();
  const auto* check_opt = cubed::cli::add_check_config_option(
      app, check_path, balancer::kDefaultConfigPath, "Validate FILE, print 'FILE: ok' or the error, exit 0 or 2");
  app.add_option("--shm", shm_name,
                 "State segment name, overriding [channels] state (the derived command/motor channel names follow)");
  app.add_flag("--auto-start", auto_start, "Start once at launch (as SIGUSR1), at cubed's first valid sample");
  app.add_flag("--identify", identify,
               "Run the identification experiment once balancing (after the jump-up), for `cubeid fit`\n"
               "(docs/calibration.md section 2). In cycles: balance settle_s; torque steps of +-step_nm,\n"
               "a new pseudo-random sign every step_interval_s for steps_s, added to the balancing\n"
               "command; balance settle_s; then, once near upright and slow, a FREE FALL with the motor\n"
               "enabled at exactly 0 N m until |phi| reaches fall_deg (or fall_max_s passes), caught\n"
               "again by the balancer. THE CUBE WILL FALL A FEW DEGREES, REPEATEDLY: keep hands and\n"
               "objects clear. Every safety check stays on; a fault or SIGUSR2 ends the experiment,\n"
               "after duration_s ([identify], 0 = until stopped) it just keeps balancing. Phases are\n"
               "logged. Record at the same time, then fit:\n"
               "  cubestat --record FILE     (phi, phi_ddot, wheel speed and torque per sample)\n"
               "  cubeid fit --in FILE       (J, m l, C_b, C_w; see cubeid --help)");
  app.add_flag("--safe-off", safe_off,
               "Drive the motor hardware to its safe state and exit, without cubed and without a\n"
               "running balancer (the unit's ExecStopPost=). It reads only [actuator] kind and the\n"
               "[actuator.hardware] keys its steps use (pwm_chip, pwm_channel, pwm_period_ns,\n"
               "pwm_polarity, duty_at_zero, enable_/brake_ chip, line, active_low, bias, brake_safe),\n"
               "never the rest of the file: a key that is missing or cannot be read falls back to its\n"
               "default, and each one it could not read is named on stderr (file, line, key, what was\n"
               "expected). A line with a TOML syntax error is named and ignored, the rest read; a file\n"
               "it cannot read at all leaves every default. A kind it cannot read (or lost with such a\n"
               "line) is taken as \"hardware\"; a bias that would pull its line away from its safe\n"
               "level becomes the pull towards it. kind = \"hardware\": the enable line inactive\n"
               "first, then PWM duty_cycle 0 and enable 0, then the brake to brake_safe; if the enable\n"
               "line cannot be set, the PWM goes to the 0 N m set value (duty_at_zero) and stays on\n"
               "instead. Every step is tried even if one fails, each failure named (file or line,\n"
               "cause); the exit status says whether every step worked: 0 yes, 1 no.\n"
               "kind = \"simulator\": nothing to drive, exit 0.");
  app.add_option("--cycles", cycles, "Exit after N cycles (tests); 0 = run until SIGTERM")->capture_default_str();
  app.add_option("--wait,--wait-s", wait_s, "Wait up to S seconds for cubed's state segment to appear")
      ->check(cubed::cli::seconds(0, 86400))
      ->capture_default_str();
  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;

  cubed::cli::resolve_check_config(*check_opt, check_path, balancer::kDefaultConfigPath);
  if (!check_path.empty()) {
    try {
      (void)balancer::load_balancer_config(check_path);
      std::printf("%s: ok\n", check_path.c_str());
      return 0;
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return config::kConfigErrorExitStatus;
    }
  }

  // Before the default file's check and the whole file's validation: neither may stop it.
  if (safe_off) return run_safe_off(config_path);

  if (const auto status = cubed::cli::check_default_config(app, config_opt->count() > 0, config_path)) return *status;
  balancer::BalancerConfig cfg;
  try {
    cfg = balancer::load_balancer_config(config_path);
    if (!shm_name.empty()) {
      cfg.channels.state = shm_name;
      balancer::check_channel_names(cfg);  // --shm and the channel names derived from it
    }
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "cube-balancer: %s\n", e.what());
    return config::kConfigErrorExitStatus;
  }
  install_signal_handlers();
  lock_memory();  // before the helper threads and the channels: their mappings are locked too
  try {
    std::optional<shm::SegmentReader> opened = open_state(cfg.channels.state, wait_s);
    if (!opened) {
      say("stopped while waiting for cubed's state segment " + cfg.channels.state + " (the motor was never on)");
      return 0;
    }
    shm::SegmentReader& state = *opened;
    const int64_t period_ns = state.period_ns();  // range-checked by open()
    if (period_ns > kMaxStatePeriodNs)
      throw shm::SegmentError(cfg.channels.state,
                              fmt::format("period_ns is {}, expected at most {} (cubed's service.period_ms <= 100): "
                                          "the balancer's deadlines are 2 periods",
                                          period_ns, kMaxStatePeriodNs));
    std::unique_ptr<balancer::Actuator> actuator = balancer::make_actuator(cfg, period_ns);
    balancer::MotorOffGuard guard(*actuator);
    say(fmt::format("state {} (writer pid {}, period {} ms), actuator {}{}", cfg.channels.state,
                    state.header().writer_pid, static_cast<double>(period_ns) * 1e-6, actuator->name(),
                    cfg.actuator == balancer::BalancerConfig::ActuatorKind::simulator
                        ? fmt::format(" (commands {}, wheel speed {})", cfg.command_channel(), cfg.motor_channel())
                        : std::string()));
    rt::LoopLogQueue log;
    block_signals(true);  // the drain thread must not take the signals
    auto drain = std::make_unique<rt::LogDrain<rt::LoopLogQueue>>(log);
    block_signals(false);
    if (auto_start) g_requests.start.store(true);
    if (identify) g_requests.identify.store(true);
    // The controller's status for monitors (cubestat): mode, reason, late and lost samples.
    auto status = shm::ChannelWriter<shm::ControllerStatus>::create(cfg.controller_channel(), period_ns);
    balancer::BalancerLoop loop(cfg, state, *actuator, g_requests, &log, &status);
    // READY=1 at the loop's first cycle (the actuator is open by then), WATCHDOG=1 while its
    // cycles advance: a hung loop is killed by systemd, then ExecStopPost='s --safe-off runs.
    block_signals(true);
    rt::SdWatchdog watchdog([&loop] { return loop.cycles(); }, period_ns, "control loop running");
    block_signals(false);
    say(auto_start ? "running; starting at the first valid sample" : "running, motor off; start with SIGUSR1");
    if (identify)
      say(fmt::format("identification experiment once balancing: steps of {} N m for {} s, falls to {} deg, for {} s "
                      "(0 = until stopped); record with cubestat --record",
                      cfg.identify.step_nm, cfg.identify.steps_s, cfg.identify.fall_deg, cfg.identify.duration_s));
    loop.run(cycles);
    drain.reset();  // flush the transitions
    const shm::ControllerStatus& st = loop.status();
    say(fmt::format("stopped after {} cycles, motor off (last mode {}, reason: {}); late samples {} (output held "
                    "{} cycles), writer lost {}, longest gap {:.2f} ms, rejected ridden through {}, faults {}",
                    loop.cycles(), balancer::to_string(loop.mode()), balancer::to_string(loop.reason()),
                    st.late_samples, st.held_cycles, st.writer_lost, static_cast<double>(st.longest_gap_ns) * 1e-6,
                    st.rejected_ridden, st.faults));
    return 0;
  } catch (const shm::SegmentError& e) {
    say(e.what());
    return 1;
  } catch (const std::exception& e) {
    say(e.what());
    return 1;
  }
}
