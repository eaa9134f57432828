// cubed: the service. Order of start-up, and why:
//   1. configuration, validated whole (exit 2 before any device or segment is touched);
//   2. the non-real-time threads (log drain, supervisor, the motor report's follower), before
//      mlockall (a thread created after it has its whole stack locked); each sets itself
//      SCHED_OTHER (rt/helper_thread.hpp), so only the loop's thread is ever SCHED_FIFO;
//   3. real-time set-up (mlockall, mallopt, prefault, SCHED_FIFO on this thread, affinity) —
//      exits, or with --allow-non-rt continues degraded, saying which step failed; holding
//      /dev/cpu_dma_latency is an optimisation, and failing it only a warning;
//   4. the segment (refuses if another cubed owns it, before the bus is touched: a second
//      instance must not reconfigure the sensors under the first);
//   5. the hardware (or the simulated cube), WHO_AM_I and configuration;
//   6. the loop, until SIGTERM/SIGINT; then the segment is marked stopped, exit 0.
#include <signal.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <sstream>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/layout.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer.hpp>

#include "cli/command_line.hpp"
#include "cli/journal_priority.hpp"
#include "config/config.hpp"
#include "config/timing_advice.hpp"
#include "loop/hardware.hpp"
#include "loop/simulation_plugin.hpp"
#include "loop/loop.hpp"
#include "estimator/estimator.hpp"
#include "hw/gpiod_chip.hpp"
#include "lsm9ds0/driver.hpp"
#include "rt/log_drain.hpp"
#include "rt/log_queue.hpp"
#include "rt/rt_setup.hpp"
#include "rt/sd_watchdog.hpp"

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int64_t> g_stop_signal_ns{0};  // when the first stop signal arrived

extern "C" void on_stop_signal(int) {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);  // async-signal-safe
  int64_t none = 0;
  g_stop_signal_ns.compare_exchange_strong(none, int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec,
                                           std::memory_order_relaxed);
  g_stop.store(true, std::memory_order_relaxed);
}

// SIGTERM/SIGINT set the stop flag. Every thread keeps them blocked (threads inherit the mask
// of their creator, and this one blocks them first); the loop's data-ready wait alone unblocks
// them, atomically with its ppoll (DataReady::set_wait_mask). So a stop signal lands only in
// that wait, which returns EINTR at once, and the loop ends within the cycle it is in: never
// lost between the check of the flag and the wait, never delivered to a helper.
sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

// Returns the mask for the wait: this thread's mask without the stop signals.
sigset_t install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the wait must return EINTR
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  const sigset_t stop = stop_signals();
  sigset_t before;
  pthread_sigmask(SIG_BLOCK, &stop, &before);
  sigdelset(&before, SIGTERM);
  sigdelset(&before, SIGINT);
  return before;
}

// One line on stderr (the journal under systemd), with its priority there.
void log_line(const std::string& line, cubed::cli::Priority priority = cubed::cli::Priority::info) {
  std::fprintf(stderr, "%scubed: %s\n", cubed::cli::journal_prefix(priority).c_str(), line.c_str());
}
void log_error(const std::string& line) { log_line(line, cubed::cli::Priority::err); }

// On the simulated cube, the simulator's own loader checks its [sim] tables (through the
// plug-in, loop/simulation_plugin.hpp); on the cube the plug-in is never loaded.
void check_simulation(const cubed::config::Config& cfg) {
  if (cfg.bus.kind == cubed::config::BusParams::Kind::fake) cubed::service::simulation_plugin().check(cfg);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cubed;

  CLI::App app{
      "cubed: real-time state estimation for the balancing cube.\n\n"
      "Woken by the IMU's data-ready edge every period, reads both LSM9DS0 in one I2C burst,\n"
      "estimates phi, phi_dot, phi_ddot and theta, and publishes them into the POSIX shared\n"
      "memory segment [shm] name, where controllers and cubestat read them without syscalls.\n\n"
      "A sample is stamped with its conversion's time: the edge's kernel timestamp, or after a\n"
      "lost edge or a read a period late, the conversion it read on the edges' grid; an edge\n"
      "less than half a period after the last sample is that conversion's late interrupt, not a\n"
      "new sample (counted in overruns). A transfer the I2C adapter ended part-way is a bus\n"
      "error (that sample is invalid). [service] period_ms must be 5: sensor 1's accelerometer,\n"
      "which the driver sets to 200 Hz, clocks the loop; data_ready.timeout_periods is in (1, 2);\n"
      "data_ready.kind = \"timer\" only with bus.kind = \"fake\". [service] watchdog = false:\n"
      "never WATCHDOG=1, whatever systemd asks.\n\n"
      "Exit status: 0 stopped by SIGTERM/SIGINT (or after --cycles); 1 a device, the segment or\n"
      "real-time set-up failed; 2 usage or configuration error.",
      "cubed"};
  std::string config_path = config::kDefaultConfigPath;
  std::string check_path;
  std::string shm_name;
  bool allow_non_rt = false;
  uint64_t max_cycles = 0;
  auto* config_opt =
      app.add_option("-c,--config", config_path, "Configuration file (TOML), then its drop-ins FILE.d/*.toml")
          ->capture_default_str();
  const auto* check_opt = cubed::cli::add_check_config_option(
      app, check_path, config::kDefaultConfigPath,
      "Validate FILE and its drop-ins FILE.d/*.toml and exit: 0 (listing the files read) if valid, "
      "2 with file:line: key: message otherwise");
  app.add_option("--shm", shm_name, "Segment name, overriding [shm] name (e.g. /cubed.test)");
  app.add_flag("--allow-non-rt", allow_non_rt,
               "Run degraded when a real-time set-up step is not permitted (the segment header "
               "records it); default: exit");
  app.add_option("--cycles", max_cycles, "Publish N samples, then exit 0 (tests, benchmarks); 0 = run until stopped");
  // The libgpiod it loaded, 1.6 or 2: which the build chose shows only here (CUBED_GPIOD_API).
  cubed::cli::add_version_flag(app, fmt::format("libgpiod {}", hw::gpiod_library_version()));
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;

  cubed::cli::resolve_check_config(*check_opt, check_path, config::kDefaultConfigPath);
  if (!check_path.empty()) {
    // "FILE: ok" on stdout; an error (file:line: key: message) on stderr, like every other error.
    std::ostringstream report;
    int status = 0;
    try {
      status = config::check_config(check_path, report, check_simulation);
    } catch (const std::exception& e) {  // the simulated cube's plug-in cannot be loaded
      report << e.what() << '\n';
      status = 1;
    }
    (status == 0 ? std::cout : std::cerr) << report.str();
    return status;
  }

  // 1. Configuration.
  if (const auto status = cubed::cli::check_default_config(app, config_opt->count() > 0, config_path)) return *status;
  config::Config cfg;
  try {
    cfg = config::load_config(config_path);
    if (!shm_name.empty()) {
      cfg.shm.name = shm_name;
      config::check_shm_names(cfg);  // --shm and the names derived from it
    }
    check_simulation(cfg);  // the simulator's [sim] tables, before anything is opened
  } catch (const config::ConfigError& e) {
    log_error(e.what());
    return config::kConfigErrorExitStatus;
  } catch (const std::exception& e) {  // the simulated cube's plug-in cannot be loaded
    log_error(e.what());
    return 1;
  }
  allow_non_rt = allow_non_rt || cfg.service.allow_non_rt;
  const int64_t period_ns = cfg.service.period_ns();
  const int64_t deadline_ns = cfg.service.deadline_ns();

  try {
    // 2. Non-real-time threads first (each sets itself SCHED_OTHER; none takes stop signals).
    const sigset_t wait_mask = install_stop_signals();
    auto log_queue = std::make_unique<rt::LoopLogQueue>();
    rt::LogDrain<rt::LoopLogQueue> drain(*log_queue);
    // The supervisor watches the loop once it exists (the pointer is published with release).
    std::atomic<const service::Loop*> running_loop{nullptr};
    std::optional<rt::SdWatchdog> supervisor;
    supervisor.emplace(
        [&running_loop] {
          const service::Loop* l = running_loop.load(std::memory_order_acquire);
          return l ? l->published() : uint64_t{0};
        },
        period_ns, "publishing", cfg.service.watchdog);
    if (!cfg.service.watchdog && rt::SdWatchdog::requested_usec() > 0)
      log_line(fmt::format("[service] watchdog = false: no WATCHDOG=1, although systemd asks for one every {} ms "
                           "(WatchdogSec=); systemd will stop cubed",
                           rt::SdWatchdog::requested_usec() / 1000),
               cli::Priority::warning);
    // The motor driver's report: opened (and reopened) by the follower's own thread; the loop
    // only reads it. Absent is not an error (no controller running yet). Created here, before
    // mlockall, like the other helpers: a thread created after it has its whole stack locked.
    service::MotorReportFollower motor_report(cfg.shm.motor_channel_name(),
                                              [](const std::string& event) { log_line("motor report: " + event); });

    // 3. Real-time set-up.
    log_line(rt::kernel_info().summary());
    rt::RtOptions rt_options;
    rt_options.priority = cfg.service.priority;
    rt_options.cpu = cfg.service.cpu;
    rt_options.hold_cpu_dma_latency = cfg.service.cpu_dma_latency;
    rt::RtSetupResult rt_result = rt::setup_realtime(rt_options);
    log_line("real-time set-up: " + rt_result.summary());
    log_line(rt::describe_loop_cpu(rt_result.scheduler, cfg.service.cpu));
    if (!rt_result.warnings().empty()) log_line("warning: " + rt_result.warnings(), cli::Priority::warning);
    bool rt_degraded = false;
    if (!rt_result.all_ok()) {
      log_line(rt_result.failures(), allow_non_rt ? cli::Priority::warning : cli::Priority::err);
      if (!allow_non_rt) {
        log_error("refusing to run without real time; pass --allow-non-rt (or [service] allow_non_rt = true) "
                  "to run degraded");
        return 1;
      }
      rt_degraded = true;
      log_line("running degraded (--allow-non-rt): the segment header records rt_degraded", cli::Priority::warning);
    }

    // 4. The segment.
    shm::WriterInfo info;
    info.period_ns = period_ns;
    info.flags = 0;
    if (rt_degraded) info.flags |= shm::kRtDegraded;
    if (cfg.service.cpu_dma_latency && !rt_result.dma_latency.held()) info.flags |= shm::kIdleStatesAllowed;
    if (cfg.bus.kind == config::BusParams::Kind::fake) info.flags |= shm::kSimulated;
    if (cfg.estimator.mode == estimator::Mode::model) info.flags |= shm::kModelEstimator;
    shm::SegmentWriter segment = shm::SegmentWriter::create(cfg.shm.name, info);

    // 5. Hardware, sensors, estimator.
    service::Hardware hardware = service::open_hardware(cfg);
    hardware.data_ready->set_wait_mask(wait_mask);
    lsm9ds0::Lsm9ds0Pair sensors(*hardware.bus, cfg.lsm9ds0);
    sensors.start();
    log_line(sensors.describe_plan());
    log_line(fmt::format("LSM9DS0 pair on {} ready; data-ready {}{}", hardware.bus->name(), hardware.data_ready->name(),
                         cfg.data_ready.kind == config::DataReadyParams::Kind::gpio
                             ? fmt::format(" (libgpiod {})", hw::gpiod_library_version())
                             : std::string()));
    estimator::Estimator estimator(cfg.estimator, cfg.calibration);

    // 6. The loop.
    service::LoopParams loop_params;
    loop_params.period_ns = period_ns;
    loop_params.deadline_ns = deadline_ns;
    loop_params.deadline_auto = cfg.service.deadline_auto;
    loop_params.bus_clock_hz = cfg.lsm9ds0.bus_clock_hz;
    loop_params.timeout_periods = cfg.data_ready.timeout_periods;
    loop_params.max_cycles = max_cycles;
    log_line(cfg.service.deadline_auto
                 ? fmt::format("deadline: \"auto\", learnt from the measured burst over the first {} cycles (until then "
                               "the period)",
                               service::AutoDeadline::kLearnCycles)
                 : fmt::format("deadline: {} ms ([service] deadline_ms)", cfg.service.deadline_ms));
    if (const std::string advice = config::deadline_advice(cfg); !advice.empty())
      log_line("warning: " + advice, cli::Priority::warning);
    auto loop = std::make_unique<service::Loop>(loop_params, *hardware.data_ready, sensors, estimator, cfg.calibration,
                                                segment, *log_queue, &motor_report);
    segment.set_running();
    log_line(fmt::format("publishing to {} every {} ms", cfg.shm.name, cfg.service.period_ms));
    running_loop.store(loop.get(), std::memory_order_release);
    loop->run(g_stop);
    const int64_t loop_end_ns = shm::monotonic_ns();
    segment.mark_stopped();
    supervisor.reset();  // joins before the loop it watches goes away
    running_loop.store(nullptr, std::memory_order_release);
    const int64_t signal_ns = g_stop_signal_ns.load(std::memory_order_relaxed);
    log_line(signal_ns == 0 ? fmt::format("stopped after {} samples", loop->published())
                            : fmt::format("stopped after {} samples; the loop ended {} us after the stop signal",
                                          loop->published(), (loop_end_ns - signal_ns) / 1000));
    return 0;
  } catch (const shm::SegmentError& e) {
    log_error(e.what());
    return 1;
  } catch (const std::exception& e) {
    log_error(e.what());
    return 1;
  }
}
