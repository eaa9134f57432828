// LogQueue / LogDrain: ordering, drop accounting, never-blocking pushes, and a 10^6-record
// producer/consumer run (label `concurrency`: also runs under ThreadSanitizer).
#include "rt/log_queue.hpp"

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "rt/log_drain.hpp"

namespace cubed::rt {
namespace {

TEST(LogQueue, FullQueueRefusesCountsAndKeepsOrder) {
  LogQueue<8> queue;
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(queue.log(Severity::info, i, "n {}", i));
  // Full: the consumer is stalled, and the producer is refused at once rather than waiting.
  for (int i = 0; i < 1000; ++i) EXPECT_FALSE(queue.log(Severity::info, 99, "n {}", 99));
  EXPECT_EQ(queue.dropped(), 1000U);
  LogRecord r;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(queue.try_pop(r));
    EXPECT_EQ(r.time_ns, i);
    EXPECT_EQ(r.args[0].kind, LogArg::Kind::i64);
    EXPECT_EQ(r.args[0].i64, i);
  }
  EXPECT_FALSE(queue.try_pop(r));
  EXPECT_TRUE(queue.log(Severity::info, 8, "n {}", 8));  // space again after the pops
}

TEST(LogQueue, KeepsArgumentKindsAndValuesPast32Bits) {
  LogQueue<4> queue;
  const int64_t big = -4'285'135'432;  // mangled by 32-bit arithmetic (cactusdynamics/cactus-rt#148)
  ASSERT_TRUE(queue.log(Severity::warning, 5'000'000'000'123, "{} {} {}", big, uint64_t(1) << 40, 2.5));
  LogRecord r;
  ASSERT_TRUE(queue.try_pop(r));
  EXPECT_EQ(r.severity, Severity::warning);
  EXPECT_EQ(r.args[0].i64, big);
  EXPECT_EQ(r.args[1].kind, LogArg::Kind::u64);
  EXPECT_EQ(r.args[1].u64, uint64_t(1) << 40);
  EXPECT_EQ(r.args[2].kind, LogArg::Kind::f64);
  EXPECT_EQ(r.args[3].kind, LogArg::Kind::none);
  EXPECT_EQ(format_log_record(r, true), "<4>[5000.000000] -4285135432 1099511627776 2.5");
  EXPECT_EQ(format_log_record(r, false), "[5000.000000] -4285135432 1099511627776 2.5");
}

TEST(LogQueue, RecordWithoutArguments) {
  LogQueue<2> queue;
  ASSERT_TRUE(queue.log(Severity::notice, 1'500'000'000, "loop started"));
  LogRecord r;
  ASSERT_TRUE(queue.try_pop(r));
  EXPECT_EQ(format_log_record(r, true), "<5>[1.500000] loop started");
}

TEST(LogQueue, BadFormatStringStillGivesALine) {
  LogRecord r;
  r.format = "missing {} {}";
  const std::string line = format_log_record(r, false);
  EXPECT_NE(line.find("bad log format"), std::string::npos) << line;
}

// The property the loop depends on: a million pushes racing a consumer; every record arrives
// intact and in order, or is counted as dropped — nothing is lost silently or duplicated.
TEST(LogQueue, MillionRecordsArriveInOrderOrAreCountedDropped) {
  constexpr uint64_t kRecords = 1'000'000;
  static LogQueue<256> queue;  // small, so the race produces both outcomes
  uint64_t producer_refused = 0;
  std::thread producer([&] {
    for (uint64_t i = 0; i < kRecords; ++i)
      if (!queue.log(Severity::debug, int64_t(i), "seq {} check {}", i, i * 3)) ++producer_refused;
  });
  uint64_t received = 0;
  int64_t last = -1;
  bool intact = true;
  bool ordered = true;
  LogRecord r;
  auto consume = [&] {
    while (queue.try_pop(r)) {
      ++received;
      ordered = ordered && r.time_ns > last;
      intact = intact && r.args[0].u64 == uint64_t(r.time_ns) && r.args[1].u64 == uint64_t(r.time_ns) * 3;
      last = r.time_ns;
    }
  };
  bool producer_done = false;
  while (!producer_done) {
    consume();
    // Stall now and then, so the queue also fills up.
    if (received % 4096 == 0) std::this_thread::yield();
    producer_done = received + queue.dropped() == kRecords;
  }
  producer.join();
  consume();
  EXPECT_TRUE(ordered);
  EXPECT_TRUE(intact);
  EXPECT_EQ(queue.dropped(), producer_refused);
  EXPECT_EQ(received + queue.dropped(), kRecords);
  RecordProperty("received", std::to_string(received));
  RecordProperty("dropped", std::to_string(queue.dropped()));
  std::printf("received %llu, dropped %llu\n", (unsigned long long)received,
              (unsigned long long)queue.dropped());
}

struct CollectingSink {
  std::mutex mutex;
  std::vector<std::string> lines;
  void operator()(std::string_view line) {
    std::lock_guard lock(mutex);
    lines.emplace_back(line);
  }
};

TEST(LogDrain, WritesEveryRecordInOrderAndReportsDrops) {
  static LogQueue<64> queue;
  CollectingSink sink;
  {
    LogDrain<LogQueue<64>> drain(queue, [&](std::string_view l) { sink(l); }, {1'000'000, false});
    for (int i = 0; i < 10'000; ++i) queue.log(Severity::info, 1'000'000'000, "record {}", i);
    drain.stop();
    EXPECT_EQ(drain.written() + queue.dropped(), 10'000U);
  }
  std::lock_guard lock(sink.mutex);
  int last = -1;
  uint64_t records = 0;
  uint64_t reported_dropped = 0;
  for (const std::string& line : sink.lines) {
    if (const auto at = line.find("record "); at != std::string::npos) {
      const int n = std::atoi(line.c_str() + at + 7);
      EXPECT_GT(n, last) << line;
      last = n;
      ++records;
    } else if (const auto d = line.find("log queue full: "); d != std::string::npos) {
      reported_dropped += std::strtoull(line.c_str() + d + 16, nullptr, 10);
    } else {
      ADD_FAILURE() << "unexpected line " << line;
    }
  }
  EXPECT_EQ(reported_dropped, queue.dropped());
  EXPECT_EQ(records + reported_dropped, 10'000U);
}

}  // namespace
}  // namespace cubed::rt
