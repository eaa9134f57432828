#include "loop/loop.hpp"

#include <cerrno>
#include <ctime>
#include <optional>

#include <cubed/shm/clock.hpp>

#include "pipeline/estimator_input.hpp"
#include "pipeline/state_status.hpp"

namespace cubed::service {

namespace {

// After a failed wait (not a timeout), pace the polling fallback by the clock so a broken
// data-ready fd cannot turn the SCHED_FIFO loop into a busy spin that starves the CPU.
void sleep_until(int64_t t_ns) noexcept {
  timespec ts{static_cast<time_t>(t_ns / shm::kNsPerSecond), static_cast<long>(t_ns % shm::kNsPerSecond)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

Loop::Loop(const LoopParams& params, hw::DataReady& data_ready, lsm9ds0::Lsm9ds0Pair& sensors,
           estimator::Estimator& estimator, const estimator::Calibration& calibration,
           shm::SegmentWriter& segment, rt::LoopLogQueue& log, MotorReportFollower* motor_report) noexcept
    : params_(params),
      data_ready_(data_ready),
      sensors_(sensors),
      estimator_(estimator),
      calibration_(calibration),
      segment_(segment),
      log_(log),
      motor_report_(motor_report),
      // While "auto" learns, the deadline is the period (auto_deadline.hpp).
      jitter_(rt::JitterParams{params.period_ns, params.deadline_auto ? params.period_ns : params.deadline_ns,
                               shm::kNsPerSecond}) {
  stats_.deadline_ns = jitter_.params().deadline_ns;
  stats_.deadline_source = params.deadline_auto ? shm::kDeadlineLearning : shm::kDeadlineFixed;
  shm::BusMeasured& measured = stats_.bus_measured;
  measured.configured_scl_hz = params.bus_clock_hz;
  measured.transfer_overhead_ns = -1;
  measured.cycle_wire_ns =
      hw::i2c_wire_time_ns(lsm9ds0::Lsm9ds0Pair::cycle_wire_count(sensors.transfer_plan()), params.bus_clock_hz);
  // What the sensors are read over, as start() found it: published with every Stats.
  shm::BusInfo& bus = stats_.bus;
  shm::set_text(bus.device, sensors.bus_name());
  shm::set_text(bus.adapter, sensors.adapter_name());
  shm::set_text(bus.transfer_plan, hw::to_string(sensors.transfer_plan()));
  bus.transfers_per_cycle = sensors.transfers_per_cycle();
  const std::optional<int> trial = sensors.plan_trial_result();
  bus.plan_trial = trial ? -*trial : -1;
}

void Loop::run(const std::atomic<bool>& stop) noexcept {
  while (!stop.load(std::memory_order_relaxed)) {
    if (params_.max_cycles != 0 && sample_seq_ >= params_.max_cycles) break;
    cycle();
  }
  // The since-start summaries are refreshed once a second; bring them up to the last cycle so
  // a reader of the stopped segment (or of a --cycles run) sees every sample counted.
  if (sample_seq_ > 0) publish_stats(true);
}

void Loop::cycle() noexcept {
  // 1. Wait for the data-ready edge; its kernel timestamp is the sample time. Without one by
  // timeout_periods after the conversion that should have raised it (a lost edge), poll: a
  // quarter period late, no sample lost.
  const auto poll_after_ns = static_cast<int64_t>(static_cast<double>(params_.period_ns) * params_.timeout_periods);
  hw::Edge edge;
  for (;;) {
    const int64_t timeout_ns = next_poll_ns_ == 0 ? poll_after_ns : next_poll_ns_ - shm::monotonic_ns();
    edge = data_ready_.wait(timeout_ns);
    // Edges queued before the first cycle are the start-up's (the data-ready source runs from
    // when it was opened), not edges the running loop was too late for.
    if (sample_seq_ > 0) overruns_ += edge.skipped;
    // An edge less than half a period after the last sample is that sample's conversion: its
    // interrupt came after the loop had polled it. Taken, it would be a second sample of the
    // same conversion with dt <= 0; it is counted with the edges not taken, and the wait goes on.
    if (edge.kind != hw::Edge::Kind::edge || sample_seq_ == 0 ||
        edge.edge_time_ns - conversion_ns_ >= params_.period_ns / 2)
      break;
    ++overruns_;
  }
  const int64_t wake_ns = shm::monotonic_ns();
  if (edge.kind == hw::Edge::Kind::error) {
    if (edge.error == EINTR) return;  // a signal: run() checks the stop flag
    ++edge_errors_;
    sleep_until(wake_ns + params_.period_ns);
  }
  const bool edge_missed = edge.kind != hw::Edge::Kind::edge;
  if (edge_missed) ++edge_timeouts_;  // the sensors are polled by their STATUS registers instead

  // 2. One I²C burst for both sensors; 3. decode happened in the driver.
  const int64_t bus_start_ns = shm::monotonic_ns();
  // The sample's time is its conversion's: the edge's timestamp, or for a poll the newest
  // conversion on the grid the edges showed (the one whose edge was lost, or a later one if the
  // poll itself came late), so dt stays a whole number of periods.
  if (!edge_missed) {
    conversion_ns_ = edge.edge_time_ns;
  } else if (next_conversion_ns_ != 0) {
    const int64_t late = bus_start_ns > next_conversion_ns_ ? (bus_start_ns - next_conversion_ns_) / params_.period_ns : 0;
    conversion_ns_ = next_conversion_ns_ + late * params_.period_ns;
  } else {
    conversion_ns_ = wake_ns;  // no edge seen yet: no grid to go by
  }
  const lsm9ds0::BurstResult burst = sensors_.read_burst();
  const int64_t bus_end_ns = shm::monotonic_ns();
  bus_meter_.add({burst.transfer_times.data(), burst.timed_transfers});
  // A read a period or more after its edge got a newer conversion: sensor 1's accelerometer
  // overwrote the edge's (ZYXOR), one conversion a period, and raised no edge for them (its
  // level was still high). The sample is the newest of them: the last grid point before the
  // wake-up, which the read follows at once (so every latency from the sample's time is >= 0).
  if (!edge_missed && burst.sensor[0].accel_overrun && wake_ns - conversion_ns_ >= params_.period_ns)
    conversion_ns_ += (wake_ns - conversion_ns_) / params_.period_ns * params_.period_ns;
  const int64_t edge_time_ns = conversion_ns_;
  // The burst's read lowers the LSM9DS0's data-ready level; the next edge is raised by the
  // first conversion after it (a period on, or more when this cycle came late), and is
  // polled for a quarter period after that one. A late loop thus never polls for a
  // conversion whose edge its own late read swallowed. The burst's end stands for the read:
  // a read that straddled a conversion may have swallowed its edge, and if it did not, that
  // edge is queued and taken at once.
  if (conversion_ns_ != 0) {
    const int64_t behind = bus_end_ns > conversion_ns_ ? (bus_end_ns - conversion_ns_) / params_.period_ns : 0;
    next_conversion_ns_ = conversion_ns_ + (behind + 1) * params_.period_ns;
    next_poll_ns_ = next_conversion_ns_ + poll_after_ns - params_.period_ns;
  }

  // 4. Estimate, with the motor driver's latest report (wheel speed, applied torque).
  read_drive(edge_time_ns);
  const estimator::Input input = pipeline::estimator_input(burst, edge_time_ns);
  const estimator::Output estimate = estimator_.update(input, pipeline::drive_input(drive_));

  // 5. Publish. The drive's wheel speed and torque are the last known when its report is not
  // fresh (kDriveFresh).
  pipeline::RawRegisters raw;
  pipeline::raw_registers(burst, raw);
  const int64_t publish_ns = shm::monotonic_ns();
  const shm::State state{
      .sample_seq = ++sample_seq_,
      .edge_time_ns = edge_time_ns,
      .publish_time_ns = publish_ns,
      .phi = estimate.phi,
      .phi_dot = estimate.phi_dot,
      .phi_ddot = estimate.phi_ddot,
      .theta = estimate.theta,
      .status = pipeline::state_status(estimate, burst, {edge_missed, publish_ns - edge_time_ns > jitter_.params().deadline_ns}) |
                pipeline::drive_status(drive_),
      .missed_edges = static_cast<uint32_t>(jitter_.counters().missed_edges + edge_timeouts_),
      .wheel_speed_rad_s = drive_.wheel_speed_rad_s,
      .motor_torque_nm = drive_.motor_torque_nm};
  segment_.publish(state, raw, shm::CycleTiming{wake_ns, bus_end_ns - bus_start_ns});
  published_.store(sample_seq_, std::memory_order_relaxed);

  // 6. Account the timing from the sample's time, as a reader of the ring sees it (edges only:
  // a polled cycle has no edge to measure from).
  rt::CycleVerdict verdict{};
  if (!edge_missed) {
    verdict = jitter_.record({edge_time_ns, wake_ns, bus_start_ns, bus_end_ns, publish_ns});
    for (uint32_t m = 0; m < shm::kMetricCount; ++m) {
      if ((m == shm::kPeriod || m == shm::kPeriodError) && !verdict.has_period) continue;
      segment_.add_latency(static_cast<shm::Metric>(m), verdict.value_ns[static_cast<std::size_t>(m)]);
    }
    if (params_.deadline_auto) learn_deadline(publish_ns);
  } else {
    jitter_.polled(edge_time_ns);
  }
  if (verdict.window_rolled || sample_seq_ == 1) measure_bus(publish_ns);
  if (state.status & shm::kSaturated) ++saturated_samples_;
  if (state.status & shm::kImplausible) ++implausible_samples_;
  if (!(state.status & shm::kValid)) ++invalid_published_;
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 6; ++a) stats_.raw[s][a] = raw[s][a];
    const estimator::SensorInput& in = input.sensor[static_cast<std::size_t>(s)];
    const estimator::Vec3 accel = estimator::apply(calibration_.sensor[static_cast<std::size_t>(s)].accel, in.accel_mps2);
    const estimator::Vec3 gyro = estimator::apply(calibration_.sensor[static_cast<std::size_t>(s)].gyro, in.gyro_rad_s);
    for (int a = 0; a < 3; ++a) {
      stats_.calibrated[s][a] = accel[static_cast<std::size_t>(a)];
      stats_.calibrated[s][3 + a] = gyro[static_cast<std::size_t>(a)];
    }
  }
  publish_stats(verdict.window_rolled);
  log_faults(burst, verdict, edge_missed, publish_ns);
}

void Loop::read_drive(int64_t edge_time_ns) noexcept {
  // A seqlock read of the driver's channel (no syscall); the follower's helper thread opens it.
  shm::MotorReport report{};
  // (A channel stuck mid-write, its writer dead, the follower hands to its helper by itself.)
  if (motor_report_ != nullptr && motor_report_->read(report) == shm::FollowResult::ok) {
    drive_ = pipeline::drive_from_report(report, edge_time_ns, shm::monotonic_ns(), params_.period_ns, drive_);
    // A channel that stays stale may be a restarted driver's old segment: look for a new one
    // (the helper, not this thread, opens it; at most once per second).
    if (!drive_.fresh && drive_reopen_limit_.allow(edge_time_ns)) motor_report_->reopen();
  } else {
    drive_.fresh = false;  // keep the last values: the published State says "last known"
  }
}

// Once a second: the bus's SCL rate and per-transfer cost from the burst's own transfer times,
// into Stats, and told in the log when first known and when either moves by more than 10 %.
void Loop::measure_bus(int64_t now_ns) noexcept {
  const hw::BusEstimate e = bus_meter_.estimate();
  shm::BusMeasured& m = stats_.bus_measured;
  m.scl_hz = e.scl_hz;
  m.transfer_overhead_ns = e.overhead_ns;
  m.transfers_timed = e.transfers;
  if (e.scl_hz == 0) return;
  const auto moved = [](double now, double before) { return before <= 0 || now > 1.1 * before || now < 0.9 * before; };
  const bool changed = moved(e.scl_hz, logged_bus_.scl_hz) ||
                       moved(static_cast<double>(e.overhead_ns), static_cast<double>(logged_bus_.overhead_ns));
  if (!changed) return;
  // A cycle's burst at the measured rate and cost, beside what the configured clock would give.
  const double configured = params_.bus_clock_hz;
  const double wire_now_ms = static_cast<double>(m.cycle_wire_ns) * 1e-6 * configured / e.scl_hz;
  const double burst_ms = wire_now_ms + static_cast<double>(sensors_.transfers_per_cycle() * e.overhead_ns) * 1e-6;
  using rt::Severity;
  if (e.scl_hz < 0.9 * configured) {
    log_.log(Severity::warning, now_ns,
             "I2C runs at ~{} kHz, not {} kHz: the core clock scales (i2c-bcm2835 divides SCL from it); pin it "
             "(config.txt core_freq_min equal to core_freq, e.g. core_freq=500 and core_freq_min=500 on a Pi 4) or "
             "set the performance governor; a cycle's burst now takes {:.2f} ms ({} µs a transfer beyond the wire)",
             (e.scl_hz + 500) / 1000, params_.bus_clock_hz / 1000, burst_ms, (e.overhead_ns + 500) / 1000);
  } else if (e.scl_hz > 1.1 * configured) {
    log_.log(Severity::warning, now_ns,
             "I2C runs at ~{} kHz, faster than the {} kHz configured (lsm9ds0.bus_clock_hz): set it to the "
             "overlay's i2c_arm_baudrate; a cycle's burst takes {:.2f} ms ({} µs a transfer beyond the wire)",
             (e.scl_hz + 500) / 1000, params_.bus_clock_hz / 1000, burst_ms, (e.overhead_ns + 500) / 1000);
  } else {
    log_.log(Severity::info, now_ns,
             "I2C measured: ~{} kHz ({} kHz configured), {} µs a transfer beyond the wire: a cycle's burst {:.2f} ms",
             (e.scl_hz + 500) / 1000, params_.bus_clock_hz / 1000, (e.overhead_ns + 500) / 1000, burst_ms);
  }
  logged_bus_ = e;
}

void Loop::learn_deadline(int64_t now_ns) noexcept {
  const std::optional<LearntDeadline> d = auto_deadline_.after_cycle(jitter_);
  if (!d) return;
  jitter_.set_deadline_ns(d->deadline_ns);
  stats_.deadline_ns = d->deadline_ns;
  stats_.deadline_source = shm::kDeadlineLearnt;
  // The margin is AutoDeadline::kComputeMarginNs (the log takes at most four numbers).
  static_assert(AutoDeadline::kComputeMarginNs == 200'000);
  if (d->capped)
    log_.log(rt::Severity::warning, now_ns,
             "deadline (auto): burst p99 {:.3f} ms + wake-up p99 {:.3f} ms + 0.2 ms exceed the period: the deadline is the "
             "period, {:.3f} ms (from the first {} cycles)",
             static_cast<double>(d->bus_p99_ns) * 1e-6, static_cast<double>(d->wakeup_p99_ns) * 1e-6,
             static_cast<double>(d->deadline_ns) * 1e-6, d->cycles);
  else
    log_.log(rt::Severity::info, now_ns,
             "deadline (auto): {:.3f} ms = burst p99 {:.3f} ms + wake-up p99 {:.3f} ms + 0.2 ms for the estimator and "
             "the publish, from the first {} cycles",
             static_cast<double>(d->deadline_ns) * 1e-6, static_cast<double>(d->bus_p99_ns) * 1e-6,
             static_cast<double>(d->wakeup_p99_ns) * 1e-6, d->cycles);
}

void Loop::publish_stats(bool window_rolled) noexcept {
  // Percentiles scan every bin: once per closed 1 s window, not every cycle.
  if (window_rolled || sample_seq_ == 1) jitter_.fill_stats(stats_);
  shm::Counters& c = stats_.counters;
  const rt::JitterCounters& j = jitter_.counters();
  const lsm9ds0::DriverCounters& d = sensors_.counters();
  c.cycles = sample_seq_;
  c.missed_edges = j.missed_edges + edge_timeouts_;
  c.edge_timeouts = edge_timeouts_;
  c.overruns = overruns_;
  c.deadline_misses = j.deadline_misses;
  c.over_period = j.over_period;
  c.bus_errors = d.bus_errors;
  c.nacks = d.nacks;
  c.whoami_errors = d.whoami_errors;
  c.register_mismatches = d.register_mismatches;
  c.reconfigurations = d.reconfigurations;
  c.stale_samples = d.stale_samples;
  c.overrun_samples = d.overrun_samples;
  c.saturated_samples = saturated_samples_;
  c.implausible_samples = implausible_samples_;
  c.invalid_published = invalid_published_;
  c.log_dropped = log_.dropped();
  c.bus_transfers = d.transfers;
  segment_.publish_stats(stats_);
}

void Loop::log_faults(const lsm9ds0::BurstResult& burst, const rt::CycleVerdict& verdict, bool edge_missed,
                      int64_t now_ns) noexcept {
  // The counters in the segment are the complete record; the log says when, at most one fault
  // line per second, and how many it held back.
  const bool fault = burst.error != 0 || burst.register_mismatch || edge_missed || verdict.lost_edges > 0 ||
                     verdict.deadline_miss;
  if (!fault || !fault_log_limit_.allow(now_ns)) return;
  using rt::Severity;
  if (burst.error != 0) {
    log_.log(Severity::warning, now_ns, "I2C burst failed: errno {} (bus errors so far {})", -burst.error,
             sensors_.counters().bus_errors);
  } else if (burst.register_mismatch) {
    log_.log(Severity::warning, now_ns, "LSM9DS0 register read back wrong; reconfigured (mismatches so far {})",
             sensors_.counters().register_mismatches);
  } else if (edge_missed) {
    log_.log(Severity::warning, now_ns,
             "no data-ready edge {:.2f} periods after the last: polled the sensors (timeouts so far {})",
             params_.timeout_periods, edge_timeouts_);
  } else if (verdict.lost_edges > 0) {
    log_.log(Severity::warning, now_ns, "{} data-ready edges lost before this one (missed so far {})",
             verdict.lost_edges, jitter_.counters().missed_edges);
  } else {
    log_.log(Severity::notice, now_ns, "deadline miss: edge to published {} ns > {} ns (misses so far {})",
             verdict.value_ns[shm::kTotal], jitter_.params().deadline_ns, jitter_.counters().deadline_misses);
  }
  if (fault_log_limit_.suppressed() > 0)
    log_.log(Severity::info, now_ns, "({} fault lines held back since the last one; the counters have them all)",
             fault_log_limit_.suppressed());
}

}  // namespace cubed::service
