// A ring slot that holds what no writer could have put there (a foreign or broken write): the
// cursor skips that one sample and counts it (lost, and corrupt), and goes on in order with the
// next; it never stalls on it, never jumps by the garbage's value, never moves backwards.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include <cubed/shm/reader.hpp>
#include <cubed/shm/writer.hpp>

#include "raw_mapping.hpp"
#include "test_names.hpp"
#include "torture.hpp"

namespace cubed::shm::test {
namespace {

std::size_t slot_at(uint64_t seq) {
  return offsetof(Segment, ring) + (seq % kRingCapacity) * sizeof(Seqlock<RingSample>);
}
// In a Seqlock the counter is the first word and the payload follows; RingSample starts with
// State, which starts with sample_seq.
constexpr std::size_t kPayload = sizeof(uint64_t);

struct Drained {
  std::vector<uint64_t> samples;
  uint64_t lost = 0;
  int calls = 0;
};

// Drains the cursor (bounded: a cursor that never ends or runs away fails here, not by hanging).
Drained drain(RingCursor& cursor) {
  Drained d;
  RingSample rs{};
  for (; d.calls < 10'000; ++d.calls) {
    const RingNext n = cursor.next(rs);
    if (n.status == RingStatus::none_yet) break;
    if (n.status == RingStatus::lost) {
      d.lost += n.lost;
      continue;
    }
    EXPECT_TRUE(consistent(rs)) << "sample " << rs.state.sample_seq;
    d.samples.push_back(rs.state.sample_seq);
  }
  return d;
}

// A writer's segment, a reader of it and a raw mapping of it to break its slots through.
struct Ring {
  explicit Ring(const std::string& what)
      : seg(what),
        writer(SegmentWriter::create(seg.name, WriterInfo{})),
        reader(SegmentReader::open(seg.name)),
        raw(seg.name, sizeof(Segment)) {}
  void publish_up_to(uint64_t last) {
    int16_t raw[kSensors][kAxes];
    while (seq < last) {
      ++seq;
      raw_for(seq, raw);
      writer.publish(state_for(seq), raw);
    }
  }
  // The sample_seq in the slot of `sample`, overwritten.
  void poke_slot_seq(uint64_t sample, uint64_t value) { raw.poke<uint64_t>(slot_at(sample) + kPayload, value); }
  ScopedName seg;
  SegmentWriter writer;
  SegmentReader reader;
  RawMapping raw;
  uint64_t seq = 0;
};

TEST(ShmRingCorrupt, ACorruptSlotIsSkippedAndCountedAndTheCursorGoesOn) {
  Ring ring("ring_corrupt");
  ring.publish_up_to(100);
  ASSERT_NE(ring.raw.mem, nullptr);
  ring.poke_slot_seq(60, 5);     // another slot's number, from the past
  ring.poke_slot_seq(70, 1000);  // another slot's number, ahead of the writer
  ring.poke_slot_seq(80, 80 + 1000 * uint64_t{kRingCapacity});  // this slot's, far ahead
  ring.raw.poke<uint64_t>(slot_at(90), 7);  // the counter odd on a slot written long ago

  RingCursor cursor = ring.reader.ring_cursor_from(50);
  const Drained d = drain(cursor);
  std::vector<uint64_t> expected;
  for (uint64_t s = 50; s <= 100; ++s)
    if (s != 60 && s != 70 && s != 80 && s != 90) expected.push_back(s);
  EXPECT_EQ(d.samples, expected);
  EXPECT_EQ(d.lost, 4U);
  EXPECT_EQ(cursor.lost_total(), 4U);
  EXPECT_EQ(cursor.corrupt_total(), 4U);
  EXPECT_EQ(cursor.next_seq(), 101U) << "never a jump by the garbage's value";

  ring.publish_up_to(101);  // and the writer's next sample comes as usual
  RingSample rs{};
  ASSERT_EQ(cursor.next(rs).status, RingStatus::sample);
  EXPECT_EQ(rs.state.sample_seq, 101U);
}

// A slot ahead of the writer's newest sample, early in the writer's life: the lap arithmetic
// (newest - capacity + 1) on it would wrap round to ~2^64.
TEST(ShmRingCorrupt, AnotherSlotsSampleNeverMakesTheResumeIndexWrap) {
  Ring ring("ring_wrap");
  ring.publish_up_to(100);
  ASSERT_NE(ring.raw.mem, nullptr);
  ring.poke_slot_seq(70, 1000);
  RingCursor cursor = ring.reader.ring_cursor_from(70);
  RingSample rs{};
  const RingNext first = cursor.next(rs);
  EXPECT_EQ(first.status, RingStatus::lost);
  EXPECT_EQ(first.lost, 1U);
  EXPECT_EQ(cursor.next_seq(), 71U);
  const Drained d = drain(cursor);
  EXPECT_EQ(d.samples.size(), 30U);
  EXPECT_EQ(cursor.next_seq(), 101U);
  EXPECT_EQ(cursor.lost_total(), 1U);
}

// A slot the writer has not reached yet may hold anything (the previous lap, garbage): the
// cursor waits for it rather than skip a sample that is still coming.
TEST(ShmRingCorrupt, ASlotNotYetPublishedIsWaitedForWhateverItHolds) {
  Ring ring("ring_ahead");
  ring.publish_up_to(100);
  ASSERT_NE(ring.raw.mem, nullptr);
  ring.poke_slot_seq(101, 12345);
  RingCursor cursor = ring.reader.ring_cursor_from(101);
  RingSample rs{};
  EXPECT_EQ(cursor.next(rs).status, RingStatus::none_yet);
  EXPECT_EQ(cursor.next_seq(), 101U);
  ring.publish_up_to(101);
  ASSERT_EQ(cursor.next(rs).status, RingStatus::sample);
  EXPECT_EQ(rs.state.sample_seq, 101U);
  EXPECT_EQ(cursor.corrupt_total(), 0U);
}

// The hot block's sample_seq is what tells "published" from "coming"; a garbage one (far ahead
// of the ring) must not make the cursor skip the samples still to come as corrupt.
TEST(ShmRingCorrupt, AGarbageHotBlockDoesNotMakeTheCursorRunAhead) {
  Ring ring("ring_hot");
  ring.publish_up_to(100);
  RingCursor cursor = ring.reader.ring_cursor_from(101);
  ASSERT_NE(ring.raw.mem, nullptr);
  ring.raw.poke<uint64_t>(offsetof(Segment, state) + kPayload, uint64_t{1} << 62);
  const Drained d = drain(cursor);
  EXPECT_TRUE(d.samples.empty());
  EXPECT_EQ(d.lost, 0U);
  EXPECT_EQ(cursor.next_seq(), 101U);
  ring.publish_up_to(103);
  const Drained after = drain(cursor);
  EXPECT_EQ(after.samples, (std::vector<uint64_t>{101, 102, 103}));
}

// A real lap still counts exactly, and the garbage of one slot in it does not change the count.
TEST(ShmRingCorrupt, ALapIsStillCountedExactly) {
  Ring ring("ring_lap");
  RingCursor cursor = ring.reader.ring_cursor_from(1);
  ring.publish_up_to(kRingCapacity + 500);
  ring.poke_slot_seq(1000, 7);  // one slot of the lap the cursor still finds holds garbage
  const Drained d = drain(cursor);
  EXPECT_EQ(d.lost, 501U) << "the 500 the lap overwrote, and the corrupt slot";
  ASSERT_FALSE(d.samples.empty());
  EXPECT_EQ(d.samples.front(), 501U);
  EXPECT_EQ(d.samples.back(), kRingCapacity + 500U);
  EXPECT_EQ(d.samples.size(), kRingCapacity - 1U);
  EXPECT_EQ(std::count(d.samples.begin(), d.samples.end(), 1000U), 0);
  EXPECT_EQ(cursor.corrupt_total(), 1U);
}

}  // namespace
}  // namespace cubed::shm::test
