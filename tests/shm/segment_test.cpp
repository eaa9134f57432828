// The segment's life cycle and its failure modes: validation errors, liveness, a writer
// killed mid-write or between writes, restarts, refusal of a second writer, exact ring
// losses, and the read-only mapping.
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <optional>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer.hpp>

#include "raw_mapping.hpp"
#include "test_names.hpp"
#include "torture.hpp"

namespace cubed::shm::test {
namespace {

using ::testing::HasSubstr;

std::string open_error(const std::string& name) {
  try {
    (void)SegmentReader::open(name);
  } catch (const SegmentError& e) {
    return e.what();
  }
  return "(no error)";
}

pid_t wait_exit(pid_t pid) {
  int status = 0;
  return ::waitpid(pid, &status, 0);
}

TEST(ShmLayout, TextFieldsAreTruncatedToFitAndAlwaysTerminated) {
  BusInfo b{};
  std::memset(&b, 'x', sizeof b);
  set_text(b.transfer_plan, "per_transaction");  // 15 characters: fits exactly
  EXPECT_STREQ(b.transfer_plan, "per_transaction");
  set_text(b.transfer_plan, "a name much longer than sixteen");
  EXPECT_EQ(std::string(b.transfer_plan), "a name much lon") << "15 characters and the NUL";
  set_text(b.device, nullptr);
  EXPECT_STREQ(b.device, "");
  for (char c : b.device) EXPECT_EQ(c, '\0') << "padded, so no old bytes leak to readers";
}

TEST(ShmSegment, MissingSegmentSaysWhatToCheck) {
  const ScopedName seg("missing");
  const std::string msg = open_error(seg.name);
  EXPECT_THAT(msg, HasSubstr(seg.name));
  EXPECT_THAT(msg, HasSubstr("does not exist"));
  EXPECT_THAT(msg, HasSubstr("systemctl status cubed"));
}

TEST(ShmSegment, InvalidNameIsRefused) {
  EXPECT_THAT(open_error("no-slash"), HasSubstr("invalid name"));
  EXPECT_THAT(open_error("/a/b"), HasSubstr("invalid name"));
  EXPECT_THROW((void)SegmentWriter::create("", WriterInfo{}), SegmentError);
}

TEST(ShmSegment, WrongMagicIsRefused) {
  const ScopedName seg("magic");
  RawMapping raw(seg.name, sizeof(Segment), true);
  ASSERT_NE(raw.mem, nullptr);
  raw.poke<uint64_t>(offsetof(Header, magic), 0x1122334455667788ULL);
  const std::string msg = open_error(seg.name);
  EXPECT_THAT(msg, HasSubstr(seg.name));
  EXPECT_THAT(msg, HasSubstr("magic is 0x1122334455667788, expected 0x4d48534445425543"));
}

TEST(ShmSegment, UninitialisedAndTooSmallSegmentsAreRefused) {
  const ScopedName zero("zero");
  RawMapping raw(zero.name, sizeof(Segment), true);
  ASSERT_NE(raw.mem, nullptr);
  EXPECT_THAT(open_error(zero.name), HasSubstr("not initialised"));
  const ScopedName small("small");
  RawMapping tiny(small.name, 16, true);
  ASSERT_NE(tiny.mem, nullptr);
  EXPECT_THAT(open_error(small.name), HasSubstr("size is 16 bytes, expected " + std::to_string(sizeof(Segment))));
}

TEST(ShmSegment, OtherAbiVersionOrLayoutIsRefused) {
  const ScopedName seg("abi");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{});
  RawMapping raw(seg.name, sizeof(Segment));
  ASSERT_NE(raw.mem, nullptr);
  EXPECT_NO_THROW((void)SegmentReader::open(seg.name));
  raw.poke<uint32_t>(offsetof(Header, abi_version), 99);
  EXPECT_THAT(open_error(seg.name), HasSubstr("ABI version is 99, expected " + std::to_string(kAbiVersion)));
  raw.poke<uint32_t>(offsetof(Header, abi_version), kAbiVersion);
  raw.poke<uint32_t>(offsetof(Header, state_block_size), 64);
  EXPECT_THAT(open_error(seg.name), HasSubstr("State block size is 64, expected 128"));
  raw.poke<uint32_t>(offsetof(Header, state_block_size), 128);
  raw.poke<uint64_t>(offsetof(Header, ring_offset), 0);
  EXPECT_THAT(open_error(seg.name), HasSubstr("ring offset is 0"));
}

TEST(ShmSegment, CreatedWithMode0640AndHeaderFilledIn) {
  const ScopedName seg("header");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{2'000'000, kSimulated | kRtDegraded});
  const int fd = ::shm_open(seg.name.c_str(), O_RDONLY, 0);
  ASSERT_GE(fd, 0);
  struct stat st {};
  ASSERT_EQ(::fstat(fd, &st), 0);
  ::close(fd);
  EXPECT_EQ(st.st_mode & 0777, 0640U);
  EXPECT_EQ(static_cast<std::size_t>(st.st_size), sizeof(Segment));
  const SegmentReader r = SegmentReader::open(seg.name);
  EXPECT_EQ(r.header().writer_pid, ::getpid());
  EXPECT_EQ(r.header().period_ns, 2'000'000);
  EXPECT_EQ(r.header().flags, kSimulated | kRtDegraded);
  EXPECT_NE(r.header().generation, 0U);
  EXPECT_EQ(r.writer_state(), WriterState::starting);
}

TEST(ShmSegment, PublishReadAndLivenessLifecycle) {
  const ScopedName seg("lifecycle");
  std::optional<SegmentWriter> w(SegmentWriter::create(seg.name, WriterInfo{1'000'000, 0}));
  const SegmentReader r = SegmentReader::open(seg.name);
  const int64_t t0 = monotonic_ns();
  EXPECT_EQ(r.liveness(t0).liveness, Liveness::starting);
  w->set_running();
  EXPECT_EQ(r.liveness(t0).liveness, Liveness::starting);  // running, but nothing published yet

  State s = state_for(7);
  s.publish_time_ns = t0;
  w->publish(s);
  State got{};
  ASSERT_EQ(r.read_state(got), ReadResult::ok);
  EXPECT_EQ(got.sample_seq, 7U);
  EXPECT_EQ(got.phi, s.phi);
  LivenessReport live = r.liveness(t0 + 1'500'000);
  EXPECT_EQ(live.liveness, Liveness::running);
  EXPECT_EQ(live.age_ns, 1'500'000);
  EXPECT_EQ(live.sample_seq, 7U);
  EXPECT_EQ(r.liveness(t0 + 2'000'001).liveness, Liveness::stale);  // no publish within 2 periods

  Stats st{};
  st.counters.cycles = 123;
  st.since_start[kTotal].p99_ns = int64_t{5} << 32;
  st.raw[1][5] = -32768;
  w->publish_stats(st);
  Stats st_got{};
  ASSERT_EQ(r.read_stats(st_got), ReadResult::ok);
  EXPECT_EQ(st_got.counters.cycles, 123U);
  EXPECT_EQ(st_got.since_start[kTotal].p99_ns, int64_t{5} << 32);
  EXPECT_EQ(st_got.raw[1][5], -32768);

  w->add_latency(kWakeup, 40'000);
  w->add_latency(kWakeup, 6'000'000'000);
  const BinCounts h = r.read_histogram(kWakeup);
  EXPECT_EQ(h.total(), 2U);
  EXPECT_EQ(r.read_histogram(kBus).total(), 0U);

  w.reset();  // clean shutdown: stopped, name unlinked, this mapping still readable
  EXPECT_EQ(r.liveness(t0).liveness, Liveness::stopped);
  ASSERT_EQ(r.read_state(got), ReadResult::ok);
  EXPECT_EQ(got.sample_seq, 7U);
  EXPECT_THAT(open_error(seg.name), HasSubstr("does not exist"));
}

TEST(ShmSegment, CleanRestartIsSeenAsANewGeneration) {
  const ScopedName seg("restart");
  std::optional<SegmentWriter> w(SegmentWriter::create(seg.name, WriterInfo{}));
  SegmentReader r = SegmentReader::open(seg.name);
  const uint64_t first = r.header().generation;
  EXPECT_FALSE(r.generation_changed());
  w.reset();
  EXPECT_FALSE(r.generation_changed());  // no segment under the name: nothing to switch to
  EXPECT_THROW(r.reopen(), SegmentError);
  EXPECT_EQ(r.header().generation, first);  // a failed reopen keeps the old mapping
  w.emplace(SegmentWriter::create(seg.name, WriterInfo{}));
  ASSERT_TRUE(r.generation_changed());
  r.reopen();
  EXPECT_EQ(r.header().generation, w->header().generation);
  EXPECT_NE(r.header().generation, first);
  EXPECT_EQ(r.writer_state(), WriterState::starting);
}

TEST(ShmSegment, ReaderMappingIsReadOnly) {
  const ScopedName seg("readonly");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{});
  const SegmentReader r = SegmentReader::open(seg.name);
  EXPECT_TRUE(r.mapped_read_only());
  // The kernel's view, not only Boost's bookkeeping: the mapping's line in /proc/self/maps.
  const auto start = reinterpret_cast<uintptr_t>(r.mapping_address());
  std::ifstream maps("/proc/self/maps");
  std::string line, perms;
  while (std::getline(maps, line)) {
    std::istringstream in(line);
    std::string range;
    in >> range >> perms;
    if (std::stoull(range.substr(0, range.find('-')), nullptr, 16) == start) break;
    perms.clear();
  }
  EXPECT_EQ(perms, "r--s") << "mapping at " << std::hex << start;
}

TEST(ShmSegment, SecondWriterIsRefusedWhileTheFirstLives) {
  const ScopedName seg("second");
  int go[2], ready[2];
  ASSERT_EQ(::pipe(go), 0);
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    char c = 0;
    {
      SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{});
      (void)!::write(ready[1], "r", 1);
      (void)!::read(go[0], &c, 1);
    }
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  try {
    (void)SegmentWriter::create(seg.name, WriterInfo{});
    ADD_FAILURE() << "second writer was not refused";
  } catch (const SegmentError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr(seg.name));
    EXPECT_THAT(std::string(e.what()), HasSubstr("live writer (pid " + std::to_string(child) + ")"));
  }
  EXPECT_NO_THROW((void)SegmentReader::open(seg.name));  // the first writer's segment is intact
  ASSERT_EQ(::write(go[1], "g", 1), 1);
  wait_exit(child);
  EXPECT_NO_THROW((void)SegmentWriter::create(seg.name, WriterInfo{}));
  for (int fd : {go[0], go[1], ready[0], ready[1]}) ::close(fd);
}

TEST(ShmSegment, SecondWriterInTheSameProcessIsRefused) {
  const ScopedName seg("second_same");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{});
  EXPECT_THROW((void)SegmentWriter::create(seg.name, WriterInfo{}), SegmentError);
}

// A child writer that publishes `samples`, optionally leaves the State counter odd as if
// killed inside publish(), then dies by SIGKILL (no destructor runs).
pid_t writer_killed(const std::string& name, int samples, bool mid_write) {
  const pid_t child = ::fork();
  if (child != 0) return child;
  SegmentWriter w = SegmentWriter::create(name, WriterInfo{1'000'000, kSimulated});
  w.set_running();
  for (int i = 1; i <= samples; ++i) {
    State s = state_for(static_cast<uint64_t>(i));
    s.publish_time_ns = monotonic_ns();
    w.publish(s);
  }
  if (mid_write) {
    RawMapping raw(name, sizeof(Segment));
    uint64_t seq = 0;
    std::memcpy(&seq, raw.mem + offsetof(Segment, state), sizeof seq);
    raw.poke<uint64_t>(offsetof(Segment, state), seq + 1);  // Seqlock's counter is its first member
  }
  ::raise(SIGKILL);
  ::_exit(1);
}

TEST(ShmSegment, WriterKilledMidWriteGivesBusyNotAHangAndDoesNotBlockARestart) {
  const ScopedName seg("midwrite");
  const pid_t child = writer_killed(seg.name, 10, true);
  ASSERT_EQ(wait_exit(child), child);
  SegmentReader r = SegmentReader::open(seg.name);
  EXPECT_EQ(r.header().writer_pid, child);
  const uint64_t old_generation = r.header().generation;
  State s{};
  const int64_t t0 = monotonic_ns();
  EXPECT_EQ(r.read_state(s), ReadResult::busy);
  EXPECT_EQ(r.liveness(monotonic_ns()).liveness, Liveness::busy);
  EXPECT_LT(monotonic_ns() - t0, kNsPerSecond) << "a bounded read must not spin for long";
  EXPECT_EQ(r.writer_state(), WriterState::running);  // it never got to say stopped
  EXPECT_FALSE(r.generation_changed());

  // The leftover of the dead writer does not block the next start; a new generation.
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{1'000'000, 0});
  EXPECT_NE(w.header().generation, old_generation);
  EXPECT_TRUE(r.generation_changed());
  RingCursor cursor = r.ring_cursor_from(1);
  r.reopen();
  EXPECT_EQ(r.header().generation, w.header().generation);
  EXPECT_EQ(r.header().writer_pid, ::getpid());
  EXPECT_EQ(r.liveness(monotonic_ns()).liveness, Liveness::starting);
  State fresh = state_for(1);
  fresh.publish_time_ns = monotonic_ns();
  w.publish(fresh);
  ASSERT_EQ(r.read_state(s), ReadResult::ok);
  EXPECT_EQ(s.sample_seq, 1U);
  RingSample rs;
  EXPECT_EQ(cursor.next(rs).status, RingStatus::sample);  // the cursor followed the reopen
  EXPECT_EQ(rs.state.sample_seq, 1U);
}

TEST(ShmSegment, WriterKilledBetweenWritesTurnsStale) {
  const ScopedName seg("killed");
  const pid_t child = writer_killed(seg.name, 5, false);
  ASSERT_EQ(wait_exit(child), child);
  const SegmentReader r = SegmentReader::open(seg.name);
  State s{};
  ASSERT_EQ(r.read_state(s), ReadResult::ok);
  EXPECT_EQ(s.sample_seq, 5U);
  const LivenessReport live = r.liveness(s.publish_time_ns + 3 * r.header().period_ns);
  EXPECT_EQ(live.liveness, Liveness::stale);
  EXPECT_EQ(live.age_ns, 3 * r.header().period_ns);
  EXPECT_NO_THROW((void)SegmentWriter::create(seg.name, WriterInfo{}));
}

TEST(ShmSegment, RingCursorReportsLossesExactly) {
  const ScopedName seg("ring");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{});
  const SegmentReader r = SegmentReader::open(seg.name);
  RingCursor cursor = r.ring_cursor();
  RingSample rs;
  EXPECT_EQ(cursor.next(rs).status, RingStatus::none_yet);
  uint64_t seq = 0;
  int16_t raw[kSensors][kAxes];
  const auto publish_up_to = [&](uint64_t last) {
    while (seq < last) {
      ++seq;
      raw_for(seq, raw);
      w.publish(state_for(seq), raw);
    }
  };
  // Drains the cursor; returns {delivered, lost} and checks every sample's content and order.
  const auto drain = [&]() {
    uint64_t delivered = 0, lost = 0;
    for (;;) {
      const uint64_t expect = cursor.next_seq();
      const RingNext n = cursor.next(rs);
      if (n.status == RingStatus::none_yet) break;
      if (n.status == RingStatus::lost) {
        lost += n.lost;
        continue;
      }
      EXPECT_EQ(rs.state.sample_seq, expect);
      EXPECT_TRUE(consistent(rs));
      ++delivered;
    }
    return std::pair{delivered, lost};
  };
  publish_up_to(100);
  EXPECT_EQ(drain(), (std::pair<uint64_t, uint64_t>{100, 0}));
  publish_up_to(100 + kRingCapacity);  // exactly one full ring: nothing lost
  EXPECT_EQ(drain(), (std::pair<uint64_t, uint64_t>{kRingCapacity, 0}));
  publish_up_to(seq + kRingCapacity + 952);  // lapped by 952
  EXPECT_EQ(drain(), (std::pair<uint64_t, uint64_t>{kRingCapacity, 952}));
  EXPECT_EQ(cursor.lost_total(), 952U);
  EXPECT_EQ(cursor.next_seq(), seq + 1);

  RingCursor late = r.ring_cursor_from(1);  // everything before seq - capacity + 1 is gone
  const RingNext first = late.next(rs);
  EXPECT_EQ(first.status, RingStatus::lost);
  EXPECT_EQ(first.lost, seq - kRingCapacity);
  EXPECT_EQ(late.next(rs).status, RingStatus::sample);
  EXPECT_EQ(rs.state.sample_seq, seq - kRingCapacity + 1);
}

// A publish time ahead of the reader's clock is not of this clock (a writer's bug, a foreign
// write): such a sample never ages, so its writer would read "running" for ever after it died.
TEST(ShmSegment, ASampleStampedInTheFutureIsStaleNotRunning) {
  const ScopedName seg("future");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{5'000'000, 0});
  w.set_running();
  const SegmentReader r = SegmentReader::open(seg.name);
  State s = state_for(1);
  s.publish_time_ns = monotonic_ns() + 3600 * kNsPerSecond;
  w.publish(s);
  EXPECT_EQ(r.liveness(monotonic_ns()).liveness, Liveness::stale);
  s = state_for(2);
  s.publish_time_ns = monotonic_ns();
  w.publish(s);
  EXPECT_EQ(r.liveness(s.publish_time_ns + 1'000'000).liveness, Liveness::running);
  EXPECT_EQ(r.liveness(s.publish_time_ns - 1'000'000).liveness, Liveness::running)
      << "a clock read just before the sample's publish: within a period";
}

// What wait_for_new_sample hands a controller right after open() may be a long-dead writer's
// last sample; fresh() says whether it may act on it.
TEST(ShmSegment, FreshIsASampleOfTheLastTwoPeriodsByThisClock) {
  const ScopedName seg("fresh");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{5'000'000, 0});
  w.set_running();
  State old = state_for(7);
  old.publish_time_ns = monotonic_ns() - kNsPerSecond;
  w.publish(old);
  const SegmentReader r = SegmentReader::open(seg.name);
  State s{};
  ASSERT_EQ(r.wait_for_new_sample(0, monotonic_ns() + kNsPerSecond, s), WaitResult::sample);
  EXPECT_EQ(s.sample_seq, 7U) << "newer than last_seq 0, although a second old";
  EXPECT_FALSE(r.fresh(s, monotonic_ns()));
  const int64_t t = monotonic_ns();
  s.publish_time_ns = t;
  EXPECT_TRUE(r.fresh(s, t + 9'000'000));
  EXPECT_FALSE(r.fresh(s, t + 11'000'000)) << "more than 2 periods";
  EXPECT_TRUE(r.fresh(s, t - 4'000'000)) << "a clock read just before the publish";
  EXPECT_FALSE(r.fresh(s, t - 3600 * kNsPerSecond)) << "stamped an hour ahead: not this clock";
  EXPECT_FALSE(r.fresh(State{}, t)) << "no sample";
}

TEST(ShmSegment, WaitForNewSampleReturnsASampleOrTimesOut) {
  const ScopedName seg("wait");
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{});
  const SegmentReader r = SegmentReader::open(seg.name);
  w.publish(state_for(1));
  State s{};
  EXPECT_EQ(r.wait_for_new_sample(0, monotonic_ns() + kNsPerSecond, s), WaitResult::sample);
  EXPECT_EQ(s.sample_seq, 1U);
  const int64_t t0 = monotonic_ns();
  EXPECT_EQ(r.wait_for_new_sample(1, t0 + 20'000'000, s), WaitResult::timeout);
  const int64_t waited = monotonic_ns() - t0;
  EXPECT_GE(waited, 20'000'000);
  EXPECT_LT(waited, 2 * kNsPerSecond);  // loose: a loaded CI machine

  // A sample published while the reader waits (past the spin phase, in the sleep phase).
  std::thread later([&] {
    ::usleep(5000);
    w.publish(state_for(2));
  });
  const int64_t t1 = monotonic_ns();
  EXPECT_EQ(r.wait_for_new_sample(1, t1 + 10 * kNsPerSecond, s), WaitResult::sample);
  later.join();
  EXPECT_EQ(s.sample_seq, 2U);
  EXPECT_TRUE(consistent(s));
  EXPECT_LT(monotonic_ns() - t1, 5 * kNsPerSecond);
}

}  // namespace
}  // namespace cubed::shm::test
