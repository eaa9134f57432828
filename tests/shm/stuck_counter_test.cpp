// A seqlock counter left odd (its writer killed mid-write, or a foreign write): the first read
// spins its budget and answers busy; every later read of that same odd value answers busy at
// once, so a reader polling every cycle (the SCHED_FIFO balancer) does not burn its core on a
// dead writer; a writer that resumes (any other counter value) is read again at once.
#include <time.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer.hpp>

#include "raw_mapping.hpp"
#include "stuck_channel.hpp"
#include "test_names.hpp"
#include "torture.hpp"

namespace cubed::shm::test {
namespace {

int64_t thread_cpu_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

constexpr int kReads = 200;

// The writer "died" between its two counter stores: the state's counter odd, the payload
// whatever it was. The writer object still lives, so it can resume (its own counter is even).
struct StuckSegment {
  explicit StuckSegment(const std::string& what)
      : seg(what), writer(SegmentWriter::create(seg.name, WriterInfo{1'000'000, 0})),
        raw(seg.name, sizeof(Segment)) {
    writer.set_running();
    for (uint64_t seq = 1; seq <= 3; ++seq) writer.publish(state_for(seq));
    const std::size_t at = offsetof(Segment, state);  // a Seqlock's counter is its first word
    raw.poke<uint64_t>(at, raw.peek<uint64_t>(at) + 1);
  }
  ScopedName seg;
  SegmentWriter writer;
  RawMapping raw;
};

TEST(ShmStuckCounter, ReadsOfTheSameOddCounterCostOneBudgetNotOneEach) {
  StuckSegment stuck("stuck");
  ASSERT_NE(stuck.raw.mem, nullptr);
  const SegmentReader r = SegmentReader::open(stuck.seg.name);
  State s{};
  const int64_t t0 = monotonic_ns();
  ASSERT_EQ(r.read_state(s), ReadResult::busy);
  const int64_t one_ns = monotonic_ns() - t0;  // the probe: one read's whole budget, this run
  EXPECT_GE(one_ns, kDefaultReadBudgetNs);

  const int64_t t1 = monotonic_ns();
  int busy = 0;
  for (int i = 0; i < kReads; ++i) busy += r.read_state(s) == ReadResult::busy ? 1 : 0;
  EXPECT_EQ(r.liveness(monotonic_ns()).liveness, Liveness::busy);
  const int64_t n_ns = monotonic_ns() - t1;
  std::printf("one stuck read %.3f ms, %d more %.3f ms\n", static_cast<double>(one_ns) * 1e-6, kReads,
              static_cast<double>(n_ns) * 1e-6);
  EXPECT_EQ(busy, kReads) << "the counter is still odd: never a read of a half-written payload";
  EXPECT_LT(n_ns, (kReads / 4) * one_ns) << "each read spun its whole budget again";

  // The writer resumes: its next store moves the counter on, and the next read sees it.
  stuck.writer.publish(state_for(4));
  ASSERT_EQ(r.read_state(s), ReadResult::ok);
  EXPECT_EQ(s.sample_seq, 4U);
  EXPECT_TRUE(consistent(s));
  EXPECT_EQ(r.liveness(monotonic_ns()).liveness, Liveness::stale) << "running again (its test times are old)";
}

// A controller waiting for its next sample on a stuck segment sleeps in the wait's steps rather
// than spinning a budget per step. The probe: the CPU time this thread gets spinning for the
// same wall time, in this run (the machine is shared: a spin gets only its share of a core).
TEST(ShmStuckCounter, AWaitOnAStuckSegmentSleepsRatherThanSpins) {
  StuckSegment stuck("stuck_wait");
  ASSERT_NE(stuck.raw.mem, nullptr);
  const SegmentReader r = SegmentReader::open(stuck.seg.name);
  constexpr int64_t kWaitNs = 200'000'000;
  const int64_t spin_cpu0 = thread_cpu_ns();
  for (const int64_t end = monotonic_ns() + kWaitNs; monotonic_ns() < end;) {
  }
  const int64_t spin_cpu_ns = thread_cpu_ns() - spin_cpu0;
  State s{};
  const int64_t cpu0 = thread_cpu_ns();
  EXPECT_EQ(r.wait_for_new_sample(3, monotonic_ns() + kWaitNs, s), WaitResult::timeout);
  const int64_t cpu_ns = thread_cpu_ns() - cpu0;
  std::printf("200 ms: spinning %.1f ms of CPU, waiting on a stuck segment %.1f ms\n",
              static_cast<double>(spin_cpu_ns) * 1e-6, static_cast<double>(cpu_ns) * 1e-6);
  EXPECT_LT(cpu_ns, spin_cpu_ns / 4) << "the wait spun on the dead writer's counter";
}

// Another odd value (a writer that came back and is mid-write now, or was restarted) is not the
// one given up on: it is retried as any read is.
TEST(ShmStuckCounter, AnotherOddValueIsRetriedAsUsual) {
  StuckSegment stuck("stuck_other");
  ASSERT_NE(stuck.raw.mem, nullptr);
  const SegmentReader r = SegmentReader::open(stuck.seg.name);
  State s{};
  ASSERT_EQ(r.read_state(s), ReadResult::busy);
  const std::size_t at = offsetof(Segment, state);
  stuck.raw.poke<uint64_t>(at, stuck.raw.peek<uint64_t>(at) + 2);  // odd again, another value
  const int64_t t0 = monotonic_ns();
  EXPECT_EQ(r.read_state(s), ReadResult::busy);
  EXPECT_GE(monotonic_ns() - t0, kDefaultReadBudgetNs) << "a new odd value gets the whole budget";
}

TEST(ShmStuckCounter, AChannelsStuckCounterCostsOneBudgetNotOneEach) {
  StuckChannel stuck("stuck_channel");
  ASSERT_NE(stuck.raw.mem, nullptr);
  const auto& r = stuck.reader;
  MotorReport m{};

  const int64_t t0 = monotonic_ns();
  ASSERT_EQ(r.read(m), ReadResult::busy);
  const int64_t one_ns = monotonic_ns() - t0;
  const int64_t t1 = monotonic_ns();
  for (int i = 0; i < kReads; ++i) EXPECT_EQ(r.read(m), ReadResult::busy);
  EXPECT_LT(monotonic_ns() - t1, (kReads / 4) * one_ns);

  m.seq = 2;
  stuck.writer.publish(m);
  ASSERT_EQ(r.read(m), ReadResult::ok);
  EXPECT_EQ(m.seq, 2U);
}

}  // namespace
}  // namespace cubed::shm::test
