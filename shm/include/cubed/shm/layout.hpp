#pragma once
// The fixed layout of the state segment. Everything is POD or lock-free atomics of
// fixed-width types, with no pointers, and every size and offset is static_asserted: the
// segment is an ABI shared by separately built processes. Change anything here and bump
// kAbiVersion — readers refuse a segment of another version (SegmentReader::open).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <cubed/shm/latency_bins.hpp>
#include <cubed/shm/seqlock.hpp>

namespace cubed::shm {

inline constexpr uint64_t kMagic = 0x4d48534445425543ULL;  // "CUBEDSHM" in little-endian bytes
// 2: State and RingSample carry the drive. 3: Stats carries the bus (BusInfo, bus_transfers).
// 4: RingSample is the State (missed_edges included) and the raw registers. 5: Stats carries
// the bus as measured (BusMeasured) and how the deadline was set; RingSample the CycleTiming.
inline constexpr uint32_t kAbiVersion = 5;
inline constexpr const char* kDefaultSegmentName = "/cubed.state";
// The user the service runs as (systemd/cubed.sysusers.conf): a reader trusts a segment owned by
// it (or by root, or by the reader's own user), nothing else (SegmentReader::open).
inline constexpr const char* kServiceUser = "cubed";

// The range of a header's period_ns that a reader accepts (and a writer may stamp): readers
// derive deadlines from it, so a value outside is refused at open, never waited on.
inline constexpr int64_t kMinPeriodNs = 10'000;                      // 10 us
inline constexpr int64_t kMaxPeriodNs = 3600LL * 1'000'000'000LL;  // an hour
// writer_pid: what Linux can hand out (PID_MAX_LIMIT, 2^22).
inline constexpr int64_t kMaxWriterPid = 4'194'304;

// ---- The hot block: one sample of the estimator, what a controller reads every cycle.
// State::status bits.
enum Status : uint32_t {
  kValid = 1U << 0,           // all outputs are trustworthy; a controller may act on them
  kSensor1Ok = 1U << 1,       // sensor 1 (radius r1) delivered a good sample this cycle
  kSensor2Ok = 1U << 2,       // sensor 2 (radius r2) delivered a good sample this cycle
  kStale = 1U << 3,           // a die returned no new data this cycle (STATUS ZYXDA clear)
  kOverrun = 1U << 4,         // a die overwrote an unread sample (STATUS ZYXOR set)
  kSaturated = 1U << 5,       // a raw value sat at the end of its full-scale range
  kImplausible = 1U << 6,     // plausibility check failed (e.g. |s1 - mu*s2| != |1-mu|*g)
  kBusError = 1U << 7,        // the I2C burst failed (NACK, timeout)
  kReconfigured = 1U << 8,    // a register mismatch was found and rewritten
  kEdgeMissed = 1U << 9,      // no data-ready edge arrived: the sensors were polled
  kWarmingUp = 1U << 10,      // filters have not converged yet
  kDeadlineMissed = 1U << 11, // this sample was published after the configured deadline
  kDriveFresh = 1U << 12,     // the motor driver's report (wheel speed, torque) was fresh
  kBrakeHolding = 1U << 13,       // the motor driver reported the wheel brake engaged
};

struct State {
  uint64_t sample_seq;       // 1, 2, 3, ... one per published sample (0 = none yet)
  int64_t edge_time_ns;      // data-ready edge of this sample, CLOCK_MONOTONIC
  int64_t publish_time_ns;   // when it was published, CLOCK_MONOTONIC
  double phi;                // tilt angle about the pivot, rad (0 = upright)
  double phi_dot;            // rad/s
  double phi_ddot;           // rad/s^2
  double theta;              // tilt towards the sensor z axis, rad
  uint32_t status;           // Status bits
  uint32_t missed_edges;     // data-ready edges missed since the writer started
  // The motor driver's report as the estimator took it this cycle (kDriveFresh; otherwise the
  // last known values, 0 before any): what the model-based mode used, and what a recording needs
  // to identify the dynamics (cubeid) in one row with the estimate.
  double wheel_speed_rad_s;  // the wheel relative to the body (ψ̇)
  double motor_torque_nm;    // T_M applied over the interval that ended at this edge
};
static_assert(std::is_trivially_copyable_v<State> && std::is_standard_layout_v<State>);
static_assert(sizeof(State) == 80);
static_assert(sizeof(Seqlock<State>) == 128, "hot block: at most two cache lines");

// ---- The statistics block.
struct Counters {
  uint64_t cycles, missed_edges, edge_timeouts, overruns, deadline_misses, over_period,
      bus_errors, nacks, whoami_errors, register_mismatches, reconfigurations, stale_samples,
      overrun_samples, saturated_samples, implausible_samples, invalid_published, log_dropped,
      bus_transfers;  // ioctl(I2C_RDWR) calls: the plan's per cycle, more on a fault cycle
};
static_assert(sizeof(Counters) == 18 * 8);

struct LatencySummary {
  int64_t min_ns, max_ns, mean_ns, p50_ns, p99_ns, p999_ns;
  uint64_t count;
};
static_assert(sizeof(LatencySummary) == 56);

enum Metric : uint32_t {
  kPeriod,       // edge to previous edge
  kPeriodError,  // |period - nominal period|
  kWakeup,       // edge to the loop running
  kBus,          // the I2C burst
  kProcessing,   // wake-up to published
  kTotal,        // edge to published
  kMetricCount
};
inline constexpr const char* kMetricNames[kMetricCount] = {"period", "period_error", "wakeup",
                                                           "bus",    "processing",   "total"};

inline constexpr int kSensors = 2;
inline constexpr int kAxes = 6;  // ax ay az gx gy gz

// The bus the writer reads its samples from, as it found it at start-up: set once, then
// published with every Stats. Text is NUL-terminated (and NUL-padded).
struct BusInfo {
  char device[32];           // "/dev/i2c-1", or "fake" on the simulated cube
  char adapter[64];          // the kernel adapter's name, e.g. "bcm2835 (i2c@7e804000)"
  char transfer_plan[16];    // "combined" (one I2C_RDWR a cycle) or "per_transaction"
  uint32_t transfers_per_cycle;  // I2C_RDWR calls of a steady-state cycle under that plan
  int32_t plan_trial;        // the adapter's answer to trying the combined form: 0 it took it,
                             // an errno (95 EOPNOTSUPP, 22 EINVAL) it refused, -1 not tried
};
static_assert(std::is_trivially_copyable_v<BusInfo> && sizeof(BusInfo) == 120);

// The bus as the writer measures it from its own transfers' times, refreshed once a second.
struct BusMeasured {
  uint32_t configured_scl_hz;    // the SCL rate the configuration asks for
  uint32_t scl_hz;               // the rate the adapter runs at, measured; 0 until known
  int64_t transfer_overhead_ns;  // what one I2C_RDWR costs beyond its wire time; -1 until known
  uint64_t transfers_timed;      // transfers the two figures come from
  int64_t cycle_wire_ns;         // a steady-state cycle's bits on the wire at configured_scl_hz
};
static_assert(std::is_trivially_copyable_v<BusMeasured> && sizeof(BusMeasured) == 32);

// Stats::deadline_source: where deadline_ns comes from.
enum DeadlineSource : uint32_t {
  kDeadlineFixed = 0,     // [service] deadline_ms, a number
  kDeadlineLearning = 1,  // "auto", still measuring the burst: deadline_ns is the period for now
  kDeadlineLearnt = 2,    // "auto", set from the measured burst
};

// Copies `text` into a fixed field, truncated to fit, always NUL-terminated.
template <std::size_t N>
constexpr void set_text(char (&field)[N], const char* text) noexcept {
  std::size_t i = 0;
  for (; i + 1 < N && text != nullptr && text[i] != '\0'; ++i) field[i] = text[i];
  for (; i < N; ++i) field[i] = '\0';
}

struct Stats {
  Counters counters;
  LatencySummary since_start[kMetricCount];
  LatencySummary last_second[kMetricCount];
  int16_t raw[kSensors][kAxes];            // latest sample's raw register values
  double calibrated[kSensors][kAxes];      // m/s^2 (a*), rad/s (g*)
  int64_t deadline_ns;                     // configured publish deadline after the edge
  uint64_t window_start_ns;                // CLOCK_MONOTONIC start of the last-second window
  BusInfo bus;
  BusMeasured bus_measured;
  uint32_t deadline_source;                // DeadlineSource
  uint32_t reserved;
};
static_assert(std::is_trivially_copyable_v<Stats> && std::is_standard_layout_v<Stats>);
static_assert(sizeof(Stats) == 144 + 2 * 6 * 56 + 24 + 96 + 8 + 8 + 120 + 32 + 8);

// ---- The histograms: one per Metric, written in place by the single writer.
// No seqlock: each bin only ever grows, so every relaxed load is a true count at some moment;
// bins of one histogram read by a reader may be up to one cycle apart from each other.
struct LatencyHistogram {
  std::atomic<uint64_t> underflow{0};
  std::atomic<uint64_t> bins[kBinCount] = {};
  std::atomic<uint64_t> overflow{0};

  // Single writer: load + store instead of a read-modify-write (no locked instruction).
  void add(int64_t ns) noexcept {
    const int b = bin_of(ns);
    std::atomic<uint64_t>& c = b == kUnderflowBin  ? underflow
                               : b == kOverflowBin ? overflow
                                                   : bins[static_cast<std::size_t>(b)];
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  [[nodiscard]] BinCounts snapshot() const noexcept {
    BinCounts out;
    out.underflow = underflow.load(std::memory_order_relaxed);
    for (std::size_t i = 0; i < static_cast<std::size_t>(kBinCount); ++i)
      out.bins[i] = bins[i].load(std::memory_order_relaxed);
    out.overflow = overflow.load(std::memory_order_relaxed);
    return out;
  }
};
static_assert(sizeof(LatencyHistogram) == (kBinCount + 2) * 8);

struct alignas(64) Histograms {
  LatencyHistogram metric[kMetricCount];
};

// ---- The ring: the last kRingCapacity samples, for recorders. Slot = sample_seq % capacity.
// The published State as it was, and the registers it was estimated from: a recording is every
// sample's state plus what cube-replay needs to run the estimator again.
// When the writer's cycle ran, for exact latency figures from a recording (the histograms'
// bins are 1/16 wide): the wake-up after the edge (for a sample with kEdgeMissed, after the
// poll's timeout) and the time its I/O took. 0 where a writer does not say.
struct CycleTiming {
  int64_t wake_time_ns;  // CLOCK_MONOTONIC
  int64_t bus_ns;
};

struct RingSample {
  State state;
  int16_t raw[kSensors][kAxes];
  CycleTiming timing;
};
static_assert(std::is_trivially_copyable_v<RingSample> && std::is_standard_layout_v<RingSample>);
static_assert(sizeof(RingSample) == 120);
static_assert(sizeof(Seqlock<RingSample>) == 128);

inline constexpr uint32_t kRingCapacity = 2048;  // 10.24 s at 200 Hz

// ---- The header: what a reader checks before trusting anything else.
enum class WriterState : uint32_t { starting = 1, running = 2, stopped = 3 };

enum WriterFlag : uint64_t {
  kRtDegraded = 1U << 0,  // the service runs without real-time priority / locked memory
  kSimulated = 1U << 1,   // the sensors are fakes driven by the cube simulator
  kModelEstimator = 1U << 2,  // estimator mode "model": phi_ddot is predicted from the identified
                              // dynamics, so it must not be used to identify them (cubeid)
  kIdleStatesAllowed = 1U << 3,  // [service] cpu_dma_latency asked for, but /dev/cpu_dma_latency
                                 // could not be held: deep idle states lengthen wake-ups
};

struct alignas(64) Header {
  std::atomic<uint64_t> magic;  // kMagic, stored (release) last when the segment is ready
  uint32_t abi_version;
  uint32_t header_size;
  uint32_t state_block_size;    // sizeof(Seqlock<State>)
  uint32_t stats_block_size;    // sizeof(Seqlock<Stats>)
  uint32_t histograms_size;     // sizeof(Histograms)
  uint32_t ring_slot_size;      // sizeof(Seqlock<RingSample>)
  uint32_t ring_capacity;
  uint32_t reserved0;
  uint64_t state_offset, stats_offset, histograms_offset, ring_offset;
  uint64_t total_size;
  int64_t writer_pid;
  uint64_t generation;          // new random value every time a writer creates the segment
  int64_t period_ns;            // nominal sample period
  uint64_t flags;               // WriterFlag bits
  int64_t created_time_ns;      // CLOCK_MONOTONIC when the writer created the segment
  std::atomic<uint32_t> writer_state;  // WriterState
};
static_assert(std::is_standard_layout_v<Header>);
static_assert(sizeof(Header) == 128);

struct Segment {
  Header header;
  Seqlock<State> state;
  Seqlock<Stats> stats;
  Histograms histograms;
  Seqlock<RingSample> ring[kRingCapacity];
};
static_assert(std::is_standard_layout_v<Segment>);
static_assert(offsetof(Segment, state) == 128);
static_assert(offsetof(Segment, state) % 64 == 0 && offsetof(Segment, stats) % 64 == 0 &&
              offsetof(Segment, histograms) % 64 == 0 && offsetof(Segment, ring) % 64 == 0);

}  // namespace cubed::shm
