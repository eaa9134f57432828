// The bridge's reading side on its own, with segments and channels this test writes, on a
// clock it chooses: a channel whose writer was killed is gone and a restarted writer's is
// followed (WatchedChannel), and /cube/status keeps coming when cubed's stats are stuck
// mid-write (SegmentSource).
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

namespace cubed::bridge {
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

TEST(WatchedChannel, AKilledWritersChannelIsGoneThenItsRestartedOneIsFollowed) {
  const std::string name = "/cubed.test." + std::to_string(::getpid()) + ".watched";
  ::shm_unlink(name.c_str());
  const int64_t t0 = shm::monotonic_ns();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // a controller that publishes "motor on" once and is killed: no destructor runs
    auto w = shm::ChannelWriter<shm::ControllerStatus>::create(name, 5 * kMs);
    w.publish(status_at(1, t0));
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  WatchedChannel<shm::ControllerStatus> ch(name);
  ChannelView<shm::ControllerStatus> v = ch.read(t0 + 10 * kMs);
  ASSERT_TRUE(v.last.has_value());
  EXPECT_EQ(v.writer, WriterView::live) << "a status 10 ms old counts as live";
  EXPECT_EQ(v.pid, child);
  EXPECT_EQ(ch.late_after(), 50 * kMs);  // 10 periods of 5 ms
  v = ch.read(t0 + 60 * kMs);
  EXPECT_EQ(v.writer, WriterView::gone) << "older than 50 ms and its process is gone";
  EXPECT_FALSE(v.live());
  EXPECT_TRUE(ch.read(t0 + 10 * kMs).writer == WriterView::gone) << "gone is for good, whatever the clock";

  // Restarted: a new generation under the name replaces the dead one's leftover.
  auto restarted = shm::ChannelWriter<shm::ControllerStatus>::create(name, 5 * kMs);
  restarted.publish(status_at(1, t0 + 2000 * kMs));
  v = ch.read(t0 + 100 * kMs);
  EXPECT_EQ(v.writer, WriterView::gone) << "looked for at most once a second";
  v = ch.read(t0 + 2001 * kMs);
  EXPECT_EQ(v.writer, WriterView::live);
  EXPECT_EQ(v.pid, ::getpid());
  // This writer lives: nothing new for longer than 50 ms is late, not gone.
  v = ch.read(t0 + 2100 * kMs);
  EXPECT_EQ(v.writer, WriterView::late);
  restarted.mark_stopped();
  EXPECT_EQ(ch.read(t0 + 2200 * kMs).writer, WriterView::stopped);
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

}  // namespace
}  // namespace cubed::bridge
