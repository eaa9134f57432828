// The bridge's reading side on its own, with segments and channels this test writes, on a
// clock it chooses: the monitors' rule (shm/writer_view.hpp, tested in tests/shm) as the
// bridge's payloads show it — a controller killed before the first look is gone, a status from
// the future is not live, cubed's writer is late by the channels' bound — and /cube/status keeps
// coming when cubed's stats are stuck mid-write.
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>

#include "fixed_segment.hpp"
#include "segment_source.hpp"

namespace cubed::topics {
namespace {

using nlohmann::json;

constexpr int64_t kMs = 1'000'000;

shm::ControllerStatus status_at(uint64_t seq, int64_t time_ns) {
  shm::ControllerStatus s{};
  s.seq = seq;
  s.time_ns = time_ns;
  s.flags = shm::kControllerMotorEnabled;
  shm::set_text(s.mode_text, "balance");
  return s;
}

TEST(SegmentSource, TheStatusKeepsComingWhileTheStatsAreStuckMidWrite) {
  cubestat::test::FixedSegment seg("bridge.stuck");
  SegmentSource source({seg.name, seg.name + ".command", seg.name + ".motor", seg.name + ".controller"},
                       [](const std::string&) {});
  const auto statuses = [](const std::vector<Message>& out) {
    int n = 0;
    for (const Message& m : out) n += m.channel == kStatusChannel;
    return n;
  };
  std::vector<Message> out;
  const int64_t now = shm::monotonic_ns();
  source.poll(now, {}, out);
  ASSERT_EQ(statuses(out), 1);

  // The stats' sequence counter odd for ever, as a writer killed inside publish_stats leaves it
  // (the counter is the Seqlock's first word; the reader below confirms it is stuck).
  auto* segment = reinterpret_cast<shm::Segment*>(reinterpret_cast<char*>(&seg.writer.histograms()) -
                                                  offsetof(shm::Segment, histograms));
  auto* counter = reinterpret_cast<std::atomic<uint64_t>*>(&segment->stats);
  counter->fetch_add(1);
  shm::Stats probe{};
  ASSERT_EQ(shm::SegmentReader::open(seg.name).read_stats(probe), shm::ReadResult::busy);
  out.clear();
  source.poll(now + 1100 * kMs, {}, out);
  EXPECT_EQ(statuses(out), 1) << "no /cube/status while the stats are stuck";
  for (const Message& m : out) {
    if (m.channel != kStatusChannel) continue;
    EXPECT_EQ(json::parse(*m.payload)["counters"]["cycles"], 11);  // the last read whole
  }
  counter->fetch_sub(1);
}

// The messages of one channel among a poll's output, parsed.
std::vector<json> payloads(const std::vector<Message>& out, ChannelId channel) {
  std::vector<json> v;
  for (const Message& m : out)
    if (m.channel == channel) v.push_back(json::parse(*m.payload));
  return v;
}

// A controller that publishes `s` once, tells the parent, and waits to be killed.
pid_t controller_publishing(const std::string& name, const shm::ControllerStatus& s) {
  int ready[2];
  if (::pipe(ready) != 0) return -1;
  const pid_t child = ::fork();
  if (child == 0) {
    auto w = shm::ChannelWriter<shm::ControllerStatus>::create(name, 5 * kMs);
    w.publish(s);
    (void)!::write(ready[1], "x", 1);
    for (;;) ::pause();
  }
  char c = 0;
  const bool ok = child > 0 && ::read(ready[0], &c, 1) == 1;
  ::close(ready[0]);
  ::close(ready[1]);
  return ok ? child : -1;
}

// A controller killed just before the bridge first looks: its status is 1 ms old, and still it
// is never shown live, not even for the first 10 periods (its process is checked on first sight).
TEST(SegmentSource, AControllerKilledBeforeTheFirstLookIsGoneAtOnce) {
  cubestat::test::FixedSegment seg("bridge.killed");
  const std::string name = seg.name + ".controller";
  const int64_t t = shm::monotonic_ns();
  const pid_t child = controller_publishing(name, status_at(1, t));
  ASSERT_GT(child, 0);
  ::kill(child, SIGKILL);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  SegmentSource source({seg.name, seg.name + ".command", seg.name + ".motor", name}, [](const std::string&) {});
  std::vector<Message> out;
  source.poll(t + kMs, {}, out);
  const std::vector<json> c = payloads(out, kControllerChannel);
  ASSERT_EQ(c.size(), 1U);
  EXPECT_EQ(c[0]["writer"], "gone") << c[0].dump();
  EXPECT_EQ(c[0]["live"], false);
  EXPECT_TRUE(c[0]["motor_enabled"].is_null()) << c[0].dump();
  ::shm_unlink(name.c_str());
}

// A status stamped ahead of this clock (a writer's bug, a foreign write) never ages: it is not
// live, so its writer's process is what decides (alive here: late).
TEST(SegmentSource, AStatusFromTheFutureIsNotLive) {
  cubestat::test::FixedSegment seg("bridge.future");
  const std::string name = seg.name + ".controller";
  const int64_t t = shm::monotonic_ns();
  const pid_t child = controller_publishing(name, status_at(1, t + 10 * shm::kNsPerSecond));
  ASSERT_GT(child, 0);
  SegmentSource source({seg.name, seg.name + ".command", seg.name + ".motor", name}, [](const std::string&) {});
  std::vector<Message> out;
  source.poll(t, {}, out);
  std::vector<json> c = payloads(out, kControllerChannel);
  ASSERT_EQ(c.size(), 1U);
  EXPECT_EQ(c[0]["writer"], "late") << c[0].dump();
  EXPECT_TRUE(c[0]["motor_enabled"].is_null()) << c[0].dump();
  ::kill(child, SIGKILL);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);
  out.clear();
  source.poll(t + 200 * kMs, {}, out);
  c = payloads(out, kControllerChannel);
  ASSERT_EQ(c.size(), 1U);
  EXPECT_EQ(c[0]["writer"], "gone") << c[0].dump();
  ::shm_unlink(name.c_str());
}

// cubed's own writer on /cube/status follows the channels' rule: live until its newest sample
// is 10 periods old (a controller's 2-period staleness, "liveness", is not a monitor's "late").
TEST(SegmentSource, CubedsWriterIsLateByTheSameRuleAsTheChannels) {
  cubestat::test::FixedSegment seg("bridge.state_late", /*period_ns=*/5 * kMs);
  shm::State newest{};
  ASSERT_EQ(shm::SegmentReader::open(seg.name).read_state(newest), shm::ReadResult::ok);
  const auto status_at_age = [&](int64_t age_ns) {
    SegmentSource source({seg.name, seg.name + ".command", seg.name + ".motor", seg.name + ".controller"},
                         [](const std::string&) {});
    std::vector<Message> out;
    source.poll(newest.publish_time_ns + age_ns, {}, out);
    const std::vector<json> s = payloads(out, kStatusChannel);
    return s.size() == 1 ? s[0] : json();
  };
  const json young = status_at_age(20 * kMs);
  EXPECT_EQ(young["liveness"], "stale") << young.dump();
  EXPECT_EQ(young["writer"], "live") << "4 periods old: stale for a controller, not late for a monitor";
  const json old = status_at_age(60 * kMs);
  EXPECT_EQ(old["writer"], "late") << old.dump();
}

}  // namespace
}  // namespace cubed::topics
