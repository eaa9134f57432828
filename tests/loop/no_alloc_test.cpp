// The steady-state loop allocates nothing and takes no page fault. The loop is built in-process
// from the library pieces in main.cpp's order (real-time set-up first, then the segment, the
// simulated hardware, the sensors, the estimator), on config/sim.toml with bus-time emulation
// off and a 1 ms period, set past the loader (which takes only the chips' 5 ms), so 10^4
// measured cycles take ~10 s; it is warmed up past one lap of
// the segment's ring (every ring slot written once, so first-touch faults are behind us).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer.hpp>

#include "alloc_counter.hpp"
#include "config/config.hpp"
#include "estimator/estimator.hpp"
#include "loop/hardware.hpp"
#include "loop/simulation_plugin.hpp"
#include "loop/loop.hpp"
#include "lsm9ds0/driver.hpp"
#include "rt/log_drain.hpp"
#include "rt/log_queue.hpp"
#include "rt/rt_setup.hpp"
#include "config_copy.hpp"

namespace cubed::test {
namespace {

constexpr uint64_t kWarmupCycles = shm::kRingCapacity + 100;
constexpr uint64_t kMeasuredCycles = 10'000;

struct ThreadFaults {
  long minor = 0;
  long major = 0;
};

ThreadFaults thread_faults() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return {u.ru_minflt, u.ru_majflt};
}

// What the loop's thread measured; filled on that thread, read after join().
struct Measurement {
  std::string setup_error;
  rt::RtSetupResult rt;
  AllocationCounts allocations;
  ThreadFaults faults_before, faults_after;
  uint64_t published_before = 0, published_after = 0;
  shm::Counters counters{};
};

// A second thread of the test reads the ring the whole measured window, as a recorder would.
struct RingCheck {
  uint64_t first_seq = 0, last_seq = 0, samples = 0, lost = 0;
  uint64_t drive_fresh = 0;  // samples that carried a fresh motor-driver report
  bool contiguous = true;
};

TEST(LoopSteadyState, NoAllocationNoPageFaultOverTenThousandCycles) {
  const std::string shm_name = "/cubed.loop_test." + std::to_string(getpid());
  const std::string config_path = write_sim_config_copy(
      {{"deadline_ms", "1"},
       {"emulate_bus_time", "false"},
       {"name", "\"" + shm_name + "\""},
       // At 1 ms a die converts every ~3-5 cycles (200-380 Hz); keep that from counting as frozen.
       {"reverify_every_cycles", "200\nstale_limit_cycles = 10"}},
      binary_dir() + "/loop_no_alloc_test.toml");
  config::Config cfg = config::load_config(config_path);
  // The loop five times faster than the chips convert (each die is then fresh every few
  // cycles): what the loader refuses, set here only to make the measured cycles many.
  cfg.service.period_ms = 1.0;
  cfg.estimator.nominal_period_s = cfg.service.period_s();
  service::load_simulation_plugin(CUBED_SIM_PLUGIN);  // as cubed finds it beside itself
  ASSERT_FALSE(cfg.bus.emulate_bus_time);
  const int64_t period_ns = 1'000'000;

  // The log drain is a non-real-time thread created before the loop's, as in main.cpp.
  auto log_queue = std::make_unique<rt::LoopLogQueue>();
  rt::LogDrain<rt::LoopLogQueue> drain(*log_queue);

  Measurement m;
  std::atomic<bool> measuring{false};
  std::atomic<bool> done{false};
  std::atomic<uint64_t> measured_first_seq{0};

  std::thread loop_thread([&] {
    rt::RtOptions options;
    options.priority = cfg.service.priority;
    options.cpu = cfg.service.cpu;
    options.hold_cpu_dma_latency = cfg.service.cpu_dma_latency;
    m.rt = rt::setup_realtime(options);
    try {
      shm::WriterInfo info;
      info.period_ns = period_ns;
      info.flags = uint64_t{shm::kSimulated} | (m.rt.all_ok() ? uint64_t{0} : uint64_t{shm::kRtDegraded});
      shm::SegmentWriter segment = shm::SegmentWriter::create(cfg.shm.name, info);
      service::Hardware hardware = service::open_hardware(cfg);
      lsm9ds0::Lsm9ds0Pair sensors(*hardware.bus, cfg.lsm9ds0);
      sensors.start();
      estimator::Estimator estimator(cfg.estimator, cfg.calibration);
      // The simulated motor driver's report, read every cycle as in main.cpp: the drive path
      // is part of what is measured.
      service::MotorReportFollower motor_report(cfg.shm.motor_channel_name());
      service::LoopParams params{period_ns, period_ns, cfg.data_ready.timeout_periods, 0};
      auto loop = std::make_unique<service::Loop>(params, *hardware.data_ready, sensors, estimator,
                                                  cfg.calibration, segment, *log_queue, &motor_report);
      segment.set_running();
      for (uint64_t c = 0; c < kWarmupCycles; ++c) loop->cycle();

      m.published_before = loop->published();
      measured_first_seq.store(m.published_before + 1, std::memory_order_release);
      measuring.store(true, std::memory_order_release);
      m.faults_before = thread_faults();
      reset_allocation_counts();
      count_allocations_on_this_thread(true);
      for (uint64_t c = 0; c < kMeasuredCycles; ++c) loop->cycle();
      count_allocations_on_this_thread(false);
      m.allocations = allocation_counts();
      m.faults_after = thread_faults();
      m.published_after = loop->published();

      shm::SegmentReader reader = shm::SegmentReader::open(cfg.shm.name);
      shm::Stats stats{};
      if (reader.read_stats(stats) == shm::ReadResult::ok) m.counters = stats.counters;
      // Let the ring reader drain the last samples before the segment goes away.
      while (!done.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      segment.mark_stopped();
    } catch (const std::exception& e) {
      m.setup_error = e.what();
      measuring.store(true, std::memory_order_release);
      done.store(true, std::memory_order_release);
    }
  });

  RingCheck ring;
  {
    while (!measuring.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (m.setup_error.empty() || measured_first_seq.load() != 0) {
      try {
        shm::SegmentReader reader = shm::SegmentReader::open(shm_name);
        const uint64_t first = measured_first_seq.load(std::memory_order_acquire);
        const uint64_t last = first + kMeasuredCycles - 1;
        shm::RingCursor cursor = reader.ring_cursor_from(first);
        uint64_t expected = first;
        ring.first_seq = first;
        const int64_t give_up_ns = shm::monotonic_ns() + 60 * shm::kNsPerSecond;
        while (expected <= last && shm::monotonic_ns() < give_up_ns && !done.load()) {
          shm::RingSample s{};
          const shm::RingNext n = cursor.next(s);
          if (n.status == shm::RingStatus::sample) {
            if (s.state.sample_seq != expected) ring.contiguous = false;
            expected = s.state.sample_seq + 1;
            ring.last_seq = s.state.sample_seq;
            ++ring.samples;
            if (s.state.status & shm::kDriveFresh) ++ring.drive_fresh;
          } else if (n.status == shm::RingStatus::lost) {
            ring.lost += n.lost;
            ring.contiguous = false;
          } else {
            std::this_thread::sleep_for(std::chrono::microseconds(500));
          }
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << "reading the segment " << shm_name << ": " << e.what();
      }
    }
    done.store(true, std::memory_order_release);
  }
  loop_thread.join();
  drain.stop();
  ASSERT_EQ(m.setup_error, "");

  std::printf("real-time set-up: %s\n", m.rt.summary().c_str());
  for (const rt::StepResult& step : m.rt.steps) {
    if (step.ok || step.skipped) continue;
    // SCHED_FIFO may be refused on a developer's machine; the memory steps may not.
    if (step.step.rfind("SCHED_FIFO", 0) == 0) {
      std::printf("note: %s not permitted (%s): measured without real-time priority\n", step.step.c_str(),
                  step.detail.c_str());
      continue;
    }
    ADD_FAILURE() << "real-time set-up step failed: " << step.step << ": " << step.detail;
  }
  std::printf("measured %llu cycles: operator new %llu, malloc family %llu, frees %llu (malloc %s); "
              "minor faults %ld, major faults %ld\n",
              static_cast<unsigned long long>(kMeasuredCycles),
              static_cast<unsigned long long>(m.allocations.operator_new),
              static_cast<unsigned long long>(m.allocations.malloc_family),
              static_cast<unsigned long long>(m.allocations.frees),
              malloc_interposed() ? "interposed" : "not interposed (sanitizer build)",
              m.faults_after.minor - m.faults_before.minor, m.faults_after.major - m.faults_before.major);

  EXPECT_EQ(m.allocations.total_allocations(), 0u) << "the loop allocated on its thread";
  EXPECT_EQ(m.allocations.frees, 0u) << "the loop freed memory on its thread";
  EXPECT_EQ(m.faults_after.minor - m.faults_before.minor, 0) << "minor page faults on the loop's thread";
  EXPECT_EQ(m.faults_after.major - m.faults_before.major, 0) << "major page faults on the loop's thread";

  EXPECT_EQ(m.published_after - m.published_before, kMeasuredCycles);
  EXPECT_EQ(m.counters.cycles, m.published_after);
  EXPECT_EQ(ring.samples, kMeasuredCycles);
  EXPECT_EQ(ring.lost, 0u);
  EXPECT_TRUE(ring.contiguous);
  EXPECT_EQ(ring.last_seq, ring.first_seq + kMeasuredCycles - 1);
  // The follower found the simulated driver's channel during the warm-up: every measured
  // sample carried a report taken in the same burst.
  EXPECT_EQ(ring.drive_fresh, kMeasuredCycles);
}

}  // namespace
}  // namespace cubed::test
