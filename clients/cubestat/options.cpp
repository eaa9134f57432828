#include "cli/command_line.hpp"
#include "options.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cubed/shm/layout.hpp>

#include "snapshot.hpp"
#include "status_letters.hpp"

namespace cubed::cubestat {
namespace {

// Every seconds value becomes int64 nanoseconds for a sleep or a deadline: at least 1 ms (the
// loops would spin below) and at most 1e7 s, 115 days (its nanoseconds and a deadline that far
// ahead fit int64 with room).
CLI::Validator seconds() { return cubed::cli::seconds(0.001, 1e7); }

std::string manual() {
  std::string m = R"(
DESCRIPTION
  Reads the state segment that the cubed service publishes (POSIX shared memory, mapped
  read-only) and shows it like vmstat: a header, then one line every INTERVAL seconds
  (default 1), COUNT times (default: until Ctrl-C). The first line shows the rate over
  the --window from the ring's timestamps, later lines the sample_seq advance over the
  interval. On a terminal the header repeats every 20 lines. cubestat only reads: it
  never disturbs the service, and its loop makes no syscall besides the clock (vDSO),
  the sleep between intervals and writing its output. When the service restarts (a new
  segment under the same name) the interval mode and --watch switch over to it.
  The segment is --shm NAME, else the [shm] name of the service's configuration (--config,
  default /etc/cubed/cubed.toml when it exists, and its drop-ins FILE.d/*.toml, as the service
  reads them), else /cubed.state. When it does not exist, cubestat lists the cubed segments
  that do (and whether their writer still lives).

COLUMNS (default and --once; the table fits 80 columns, --wide adds the ones marked *)
  seq        sample_seq of the latest sample (1, 2, 3, ... one per published sample)
  rate_Hz    samples per second over the line's interval (first line: over --window)
  phi_deg    tilt angle about the pivot, degrees (0 = upright, +-45 = lying on a face)
  dphi_dps   phi_dot, degrees per second
  ddphi_rs2  phi_ddot, rad/s^2
* theta_deg  tilt towards the sensor z axis, degrees
  status     the letters of the set status bits (below), "+" for a set bit without a
             letter; --wide: every letter position and the whole mask in hex
  state      ok | POLLED (valid, but most of the last 40 samples came without a
             data-ready edge, E: the line does not fire; check [data_ready] chip and
             line, and the wire) | INVALID (latest sample not valid: faulted or
             warming up) | STARTING (no sample yet) | STALE (no new sample within 2
             periods) | BUSY (writer died mid-write) | STOPPED (writer shut down)
  wk99_us    wake-up latency (data-ready edge to the loop running), p99 of the last
* wkmax_us   second, and its maximum, microseconds
  pr99_us    processing time (wake-up to published), p99 and maximum of the last
* prmax_us   second, microseconds ('-': no figures yet)
* dl_miss    samples published after the configured deadline, since start
* bus_err    failed I2C bursts, since start
  Percentiles are the upper edge of the writer's histogram bin (at most 6.25 % above the
  true value, the safe side), clamped to the exact min and max.
  With --window S also: win_Hz (mean rate over the window) and permin_us, permax_us,
  persd_us (min, max and standard deviation of the period between samples over it).

STATUS LETTERS (a '.' in a position means the bit is clear)
)";
  for (const StatusLetter& l : kStatusLetters) m += fmt::format("  {}  0x{:04x}  {}\n", l.letter, l.bit, l.meaning);
  m += R"(  A healthy sample reads "V12..........." (plus M when a motor driver reports); the hex mask shows bits without a letter too.

JSON (--json, one object per line; --once --json prints exactly one)
  seq, rate_hz, phi_rad, phi_dot_rad_s, phi_ddot_rad_s2, theta_rad, wheel_speed_rad_s,
  motor_torque_nm, drive_fresh (the motor driver's report, M), status (the mask),
  status_hex, status_letters, valid, stale (true when no new sample is coming: stale,
  busy, stopped or starting), verdict (the state column), healthy, recent {samples,
  polled} (the last 40 samples and how many had E), liveness, age_ns,
  edge_time_ns, publish_time_ns, missed_edges, writer {state, pid, generation,
  period_ns, flags [rt_degraded, simulated, model_estimator, idle_states_allowed (the
  writer could not hold /dev/cpu_dma_latency)]}, rate_window {window_ns, periods, rate_hz, period_mean_ns,
  period_min_ns, period_max_ns, period_stddev_ns}, latency {period, period_error,
  wakeup, bus, processing, total: {since_start, last_second: {count, min_ns, mean_ns,
  max_ns, p50_ns, p99_ns, p999_ns}}}, counters {every counter by name; bus_transfers
  counts ioctl(I2C_RDWR) calls}, deadline_ns, deadline_source (fixed: deadline_ms; learning:
  "auto", still measuring, the period until then; auto: learnt from the measured burst),
  bus {device, adapter (the kernel's name of the I2C controller), transfer_plan (combined:
  one transfer a cycle; per_transaction: one per die, as on every Raspberry Pi),
  transfers_per_cycle, plan_trial (what the adapter said to the combined form at
  start-up), configured_scl_hz, scl_hz and transfer_overhead_ns (measured from the burst's
  own transfer times, once a second; null until known: a Pi whose core clock scales shows
  an SCL below the configured rate), transfers_timed, cycle_wire_ns (a cycle's bits at the
  configured rate)}, controller (null when no controller publishes
  on <segment>.controller) {live (writer running), writer (running | late | stopped | gone,
  below), writer_pid, mode, reason, stopped, age_ns, torque_nm, motor_enabled, brake,
  holding (no new sample: the last command held; these four null unless live),
  sample_seq, late_samples (came after the
  2-period deadline, writer alive), held_cycles, writer_lost (times the writer was found
  stopped or gone), rejected_ridden, faults, longest_gap_ns}. Values that do not exist yet are null. With --hist also: histograms {wakeup,
  processing: {total, underflow, overflow, bins [{lo_ns, hi_ns, count}]}}.

HISTOGRAMS (--hist)
  Like cyclictest -h: for wake-up and processing latency, since the writer started,
  one row per non-empty bin with its range [lo, hi) in microseconds and its count, then
  the underflow (< 0) and overflow (>= 2^33 ns) counts and the writer's summary. Bins
  are log-linear, at most 6.25 % of their lower edge wide.

RECORDING (--record FILE)
  Writes every sample published from now on, each exactly once, in the raw-log CSV
  format (t_ns = data-ready edge time, CLOCK_MONOTONIC ns; s1_ax..s2_gz = raw register
  values) with the estimate as extra columns phi,phi_dot,phi_ddot,theta (rad, rad/s,
  rad/s^2, rad), status, seq, then the motor driver's report as the estimator took it:
  wheel_speed (rad/s), motor_torque_nm, brake, drive_fresh (0/1), and last t_s, the
  edge time again in seconds (PlotJuggler: File -> Load data, time column t_s). The file
  is what cube-replay replays and what `cubeid fit --in FILE` identifies the dynamics from.
  It reads the segment's ring of )";
  m += fmt::format("{} samples ({:.2f} s at 200 Hz)", shm::kRingCapacity, shm::kRingCapacity / 200.0);
  m += R"(
  every --poll seconds; samples overwritten before it read them are reported on stderr
  with their seq range when it happens, and counted in the summary at the end. Stops on
  Ctrl-C / SIGTERM, after --duration S or --samples N, or when the writer stops; the
  file is flushed after every poll.

  FILE.mcap (or --format mcap) writes MCAP instead, the recording format Foxglove,
  PlotJuggler and Python's mcap open: every sample likewise (a loss reported when it
  happens, by count), on the topics and JSON
  Schemas cube-bridge serves live (/cube/state with log time = the edge time, /cube/jitter,
  /cube/controller, /cube/status), so docs/foxglove-layout.json shows a recording as it
  shows the cube. Chunks of a second, compressed by --compression (zstd, lz4 or none),
  indexed for seeking; the summary is written when the recording ends (a recording cut
  short keeps every chunk written before: `mcap recover` mends it). A Metadata record
  "cubed" gives the segment and unix_minus_monotonic_ns, the offset from the log times'
  CLOCK_MONOTONIC to Unix time at the start. cube-replay --in, cubecal fit and cubeid fit
  --in read it as the CSV recording of the same samples (the same rows, the same results).

WATCH (--watch)
  A full-screen view redrawn at 10 Hz: the latest sample, status, rate over --window,
  every latency summary, every counter, the controller's status line (below), and a
  sparkline of phi over the last 10 s from the ring.

CHANNELS (--channels; also in --watch, and as "channels" in --json)
  Every shared-memory object of the cube, like PX4's `uorb top`: the state segment and
  the channels named after it, <segment>.command (the controller's motor command),
  <segment>.motor (the motor driver's report) and <segment>.controller (the
  controller's status), one line each:
    channel  kind  writer (pid)  state  rate Hz  age ms
  kind: "state" or the channel's payload kind (MOTORCMD, MOTORREP, CTRLSTAT); writer:
  the object's owner and the writer's pid; state: running | starting (nothing
  published yet) | late (nothing new for 10 of its periods, at least 50 ms, its process
  alive: it hangs) | stopped (shut down cleanly) | gone (its process died: kill -9, a
  crash) | absent (no such channel) | REFUSED (written by a user it does not trust:
  cube-balancer for the channels, and for the motor report also the --writer user,
  cubed on the simulated cube; its owner is shown, and a line under the table says
  why); rate: publishes per second since the previous table (--once: over
  --poll seconds, default 0.2); age: now minus the newest message's own time stamp.
  This is the monitors' one rule (cube-bridge's too); --channels exits 1 while a channel
  there is not running, or is REFUSED. A gone or stopped writer's channel is looked for
  again once a second: a restarted writer's (a new generation) replaces its row.
  JSON: channels [{name, kind, carries, present, writer_user, writer_pid, writer,
  refused, rate_hz, age_ns, messages}] (rate_hz is null on the first object).

CONTROLLER
  A controller beside cubed (cube-balancer) publishes its status on <segment>.controller;
  --once prints it under the row, --watch and --json show it:
    controller MODE (REASON), torque T N m[, HOLDING]; late N (held C),
    writer lost W, ridden R, faults F, longest gap G ms
  A status is current only while its writer runs and it is at most 10 of the channel's
  periods old (at least 50 ms; the channel table's and cube-bridge's rule). A controller
  that shut down (STOPPED), whose process died (GONE: kill -9, a crash; looked at when it
  is first seen and as soon as it is not current) or whose status is older (LATE: it
  hangs, or is stopped by a signal) shows its last mode and reason, then WORD (pid P,
  last status A ms ago) instead of the torque: its last torque, motor enable, brake and
  holding are never shown as current (null in --json).
  A controller started again (a new channel under the name) is shown within a second.
  late: samples that came after the 2-period deadline while cubed lived (the controller
  held its last command meanwhile, C cycles in all); writer lost: times cubed was found
  stopped or gone (the motor then goes off at once); ridden: samples not valid or
  implausible that were ridden through; longest gap: between two samples' publish times. Ctrl-C or SIGTERM end it; the terminal (cursor, alternate screen) is
  restored.

EXIT STATUS
  0  healthy: the writer is running, a new sample arrived within 2 nominal periods,
     the latest sample has the V (valid) bit, and at most half of the last 40 came
     without a data-ready edge.
  1  stale or faulted: no new sample within 2 periods, the writer stopped or died
     mid-write, no sample yet, the latest sample is not valid, or the data-ready line
     does not fire (POLLED). In interval mode and
     with --watch, the exit status is the worst seen over the whole run (a single bad
     line makes it 1), also when Ctrl-C ends it. With --record: 1 if any sample was lost.
  2  usage or segment error: bad command line, no such segment, not readable, ABI
     mismatch, or the --record file could not be written. The message says what to do.
     Every seconds value (INTERVAL, --window, --poll, --duration) must be a finite number
     from 0.001 to 1e7 (115 days): inf, nan, 0, a negative or a larger one is refused
     before anything runs, naming the flag.

EXAMPLES
  cubestat                        one line per second until Ctrl-C
  cubestat 1 10                   every second, 10 lines
  cubestat 0.2 --window 5         every 0.2 s, with period statistics over 5 s
  cubestat --once && echo healthy health check for scripts (exit status above)
  cubestat --once --json | jq .rate_hz
  cubestat --hist                 latency histograms
  cubestat --watch                full-screen view
  cubestat --channels --once      who writes what, how often, how fresh
  cubestat --record run.csv --duration 60
  cubestat --record run.mcap --duration 60 --compression lz4
  cubestat --shm /cubed.test 1 5  another segment
)";
  return m;
}

}  // namespace

std::optional<Options> parse_options(int argc, char** argv, int& exit_status) {
  Options o;
  o.shm = shm::kDefaultSegmentName;
  o.writer = shm::kServiceUser;
  CLI::App app{"cubestat - monitor of the cubed state segment (shared memory)", "cubestat"};
  app.footer(manual());
  app.get_formatter()->column_width(26);
  app.add_option("interval", o.interval_s, "Seconds between lines (default 1)")->check(seconds());
  app.add_option("count", o.count, "Number of lines, then exit (default: until Ctrl-C)")->check(cubed::cli::positive());
  auto* shm_opt = app.add_option("--shm", o.shm, "Segment name (default: [shm] name of --config, else /cubed.state)");
  app.add_option("--config", o.config,
                 "The service's configuration, whose [shm] name (with its drop-ins FILE.d/*.toml) is the segment "
                 "(default /etc/cubed/cubed.toml when it exists)")
      ->type_name("FILE")
      ->excludes(shm_opt);
  app.add_option("--writer", o.writer,
                 "The user (name or uid) cubed runs as: a segment owned by anyone else but root or you is refused "
                 "(default cubed)")
      ->type_name("USER");
  auto* once = app.add_flag("--once", o.once, "Print one line (or one JSON object) and exit");
  auto* json = app.add_flag("--json", o.json, "One JSON object per line instead of the table");
  auto* hist = app.add_flag("--hist", o.hist, "Print the wake-up and processing histograms and exit");
  auto* watch = app.add_flag("--watch", o.watch, "Full-screen view refreshing at 10 Hz");
  auto* channels = app.add_flag("--channels", o.channels,
                                "Every channel beside the state: its writer, rate and age, every INTERVAL (--once: one table)");
  app.add_flag("--wide", o.wide, "The table with every column (theta, status mask, maxima, counters); default: 80 columns");
  auto* record = app.add_option("--record", o.record, "Record every published sample to FILE (CSV, or MCAP for FILE.mcap)")
                     ->type_name("FILE");
  std::string format;
  app.add_option("--format", format, "With --record: csv or mcap (default: mcap for FILE.mcap, else csv)")
      ->type_name("FORMAT")->check(CLI::IsMember({"csv", "mcap"}))->needs(record);
  auto* compression = app.add_option("--compression", o.compression,
                                     "With an MCAP recording: none, zstd or lz4 for its chunks (default zstd)")
                          ->type_name("C")->check(CLI::IsMember({"none", "zstd", "lz4"}))->needs(record);
  app.add_option("--duration", o.duration_s, "With --record: stop after S seconds")
      ->type_name("S")->check(seconds())->needs(record);
  app.add_option("--samples", o.samples, "With --record: stop after N samples")
      ->type_name("N")->check(cubed::cli::positive())->needs(record);
  app.add_option("--poll", o.poll_s,
                 "With --record: seconds between reads of the ring; with --channels --once: the rate's span (default 0.2)")
      ->type_name("S")->check(seconds());
  auto* window = app.add_option("--window", o.window_s, "Seconds of ring history for the rate statistics (default 1)")
                     ->type_name("S")->check(seconds());
  watch->excludes(once)->excludes(json)->excludes(hist)->excludes(record);
  record->excludes(once)->excludes(json)->excludes(hist);
  channels->excludes(watch)->excludes(hist)->excludes(record);
  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) {
    exit_status = *status;
    return std::nullopt;
  }
  o.window_given = window->count() > 0;
  if (o.record) {
    const std::string& f = *o.record;
    o.record_mcap = format.empty() ? f.size() > 5 && f.compare(f.size() - 5, 5, ".mcap") == 0 : format == "mcap";
    if (!o.record_mcap && compression->count() > 0) {
      fmt::print(stderr, "cubestat: --compression applies to an MCAP recording (--record FILE.mcap or --format mcap), "
                         "not to the CSV {}\n", f);
      exit_status = kExitUsage;
      return std::nullopt;
    }
  }
  o.shm_given = shm_opt->count() > 0;
  const bool positional = app.count("interval") > 0;
  if (positional && (o.once || o.hist || o.watch || o.record)) {
    fmt::print(stderr,
               "cubestat: [interval [count]] only applies to the table, --channels and --json modes; see `cubestat --help`\n");
    exit_status = kExitUsage;
    return std::nullopt;
  }
  return o;
}

}  // namespace cubed::cubestat
