// The monitors' one rule for a writer (writer_view.hpp), on a clock the test chooses: live while
// its newest message is at most 10 periods (at least 50 ms) old, late after that while its process
// lives, gone once its process is (looked at on first sight and as soon as it is no longer live),
// stopped when it says so; and ChannelWatch, which follows a restarted writer's new channel.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/channel_watch.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/writer_view.hpp>

#include "test_names.hpp"

namespace cubed::shm {
void PrintTo(WriterView v, std::ostream* os) { *os << to_string(v); }  // gtest's messages
}  // namespace cubed::shm

namespace cubed::shm::test {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kPeriod = 5 * kMs;

// A writer stamp of this process (alive) or of `pid`, made at `created_ns`.
WriterStamp stamp(pid_t pid, int64_t created_ns, WriterState state = WriterState::running, uint64_t generation = 7) {
  return {pid, generation, created_ns, kPeriod, state};
}

// A child that has exited and been reaped: its pid names no process of ours any more.
pid_t reaped_child() {
  const pid_t child = ::fork();
  if (child == 0) _exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

// A child that waits, alive, until it is killed (-1 if fork failed).
pid_t paused_child() {
  const pid_t child = ::fork();
  if (child == 0) {
    ::pause();
    _exit(0);
  }
  return child;
}

TEST(WriterView, LateAfterTenPeriodsAndNeverSoonerThan50Ms) {
  EXPECT_EQ(late_after_ns(5 * kMs), 50 * kMs);
  EXPECT_EQ(late_after_ns(1 * kMs), 50 * kMs) << "at least 50 ms: a VM stall is not a dead writer";
  EXPECT_EQ(late_after_ns(20 * kMs), 200 * kMs);
  // A header's period is another process's word: clamped to what a reader accepts, never overflowing.
  EXPECT_EQ(late_after_ns(std::numeric_limits<int64_t>::max()), kLateAfterPeriods * kMaxPeriodNs);
  EXPECT_EQ(late_after_ns(-1), kMinLateNs);
  EXPECT_STREQ(to_string(WriterView::late), "late");
}

TEST(WriterView, ALivingWriterIsLiveThenLateByItsNewestMessagesAge) {
  const int64_t t0 = monotonic_ns();
  const WriterStamp me = stamp(::getpid(), t0 - kMs);
  WriterWatch w;
  EXPECT_EQ(w.view(me, std::nullopt, t0), WriterView::none) << "nothing written yet";
  EXPECT_EQ(w.view(me, t0, t0 + 50 * kMs), WriterView::live) << "10 periods old";
  EXPECT_EQ(w.view(me, t0, t0 + 50 * kMs + 1), WriterView::late);
  EXPECT_EQ(w.view(me, t0 + 50 * kMs, t0 + 51 * kMs), WriterView::live) << "a new message: live again";
  // Stamped ahead of this clock by more than the bound: it would never age.
  EXPECT_EQ(w.view(me, t0 + 200 * kMs, t0), WriterView::late);
  EXPECT_EQ(w.view(me, std::numeric_limits<int64_t>::min(), t0), WriterView::late) << "no overflow";
  EXPECT_EQ(w.view(stamp(::getpid(), t0 - kMs, WriterState::stopped), t0, t0), WriterView::stopped);
}

TEST(WriterView, ADeadWritersFreshMessageIsGoneAtFirstSightAndForGood) {
  const int64_t t0 = monotonic_ns();
  const WriterStamp dead = stamp(reaped_child(), t0 - 1000 * kMs);
  WriterWatch w;
  EXPECT_EQ(w.view(dead, t0, t0 + kMs), WriterView::gone) << "1 ms old, but its process is gone";
  EXPECT_TRUE(w.gone());
  EXPECT_EQ(w.view(dead, t0 + 2 * kMs, t0 + 3 * kMs), WriterView::gone) << "gone is for good, whatever it shows";
  // Another writer under the name (a new generation) is judged afresh.
  EXPECT_EQ(w.view(stamp(::getpid(), t0, WriterState::running, 8), t0, t0 + kMs), WriterView::live);
}

TEST(WriterView, AWriterKilledWhileLiveIsGoneAsSoonAsItIsNoLongerLive) {
  const int64_t t0 = monotonic_ns();
  const pid_t child = paused_child();
  ASSERT_GE(child, 0);
  const WriterStamp w = stamp(child, monotonic_ns());  // its channel, created after the child started
  WriterWatch watch;
  EXPECT_EQ(watch.view(w, t0, t0 + kMs), WriterView::live);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(watch.view(w, t0, t0 + 2 * kMs), WriterView::live) << "a live writer's process is not looked at";
  EXPECT_EQ(watch.view(w, t0, t0 + 51 * kMs), WriterView::gone) << "looked at the moment it stopped being live";
}

TEST(WriterView, AStoppedProcessIsLateNotGone) {
  const int64_t t0 = monotonic_ns();
  const pid_t child = paused_child();
  ASSERT_GE(child, 0);
  ::kill(child, SIGSTOP);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, WUNTRACED), child);
  const WriterStamp stopped = stamp(child, monotonic_ns());
  WriterWatch w;
  EXPECT_EQ(w.view(stopped, t0, t0 + 60 * kMs), WriterView::late);
  EXPECT_EQ(w.view(stopped, t0, t0 + 600 * kMs), WriterView::late);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
}

ControllerStatus status_at(uint64_t seq, int64_t time_ns) {
  ControllerStatus s{};
  s.seq = seq;
  s.time_ns = time_ns;
  return s;
}

// A controller publishes once and is killed (no destructor runs), then a new one takes the name.
TEST(ChannelWatch, AKilledWritersChannelIsGoneThenItsRestartedOneIsFollowed) {
  const ScopedName name("watched");
  const int64_t t0 = monotonic_ns();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto w = ChannelWriter<ControllerStatus>::create(name.name, kPeriod);
    w.publish(status_at(1, t0));
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  ChannelWatch<ControllerStatus> ch(name.name);
  ChannelView<ControllerStatus> v = ch.read(t0 + 10 * kMs);
  ASSERT_TRUE(v.last.has_value());
  EXPECT_EQ(v.last->seq, 1U) << "its last message stays readable";
  EXPECT_EQ(v.writer, WriterView::gone) << "10 ms old, and its process is gone";
  EXPECT_FALSE(v.live());
  EXPECT_EQ(v.pid, child);

  auto restarted = ChannelWriter<ControllerStatus>::create(name.name, kPeriod);
  restarted.publish(status_at(1, t0 + 2000 * kMs));
  EXPECT_EQ(ch.read(t0 + 100 * kMs).writer, WriterView::gone) << "looked for at most once a second";
  v = ch.read(t0 + 2001 * kMs);
  EXPECT_EQ(v.writer, WriterView::live) << "the new generation, mapped in place of the old";
  EXPECT_EQ(v.pid, ::getpid());
  ASSERT_NE(ch.reader(), nullptr);
  EXPECT_EQ(ch.reader()->header().generation, restarted.header().generation);
  EXPECT_EQ(ch.read(t0 + 2051 * kMs).writer, WriterView::late) << "its writer lives: late, not gone";
  restarted.mark_stopped();
  EXPECT_EQ(ch.read(t0 + 2100 * kMs).writer, WriterView::stopped);
}

TEST(ChannelWatch, NoChannelIsNoneAndFoundWhenItComes) {
  const ScopedName name("watched_absent");
  ChannelWatch<ControllerStatus> ch(name.name);
  const int64_t t0 = monotonic_ns();
  ChannelView<ControllerStatus> v = ch.read(t0);
  EXPECT_EQ(v.writer, WriterView::none);
  EXPECT_FALSE(v.last.has_value());
  EXPECT_EQ(ch.reader(), nullptr);
  auto w = ChannelWriter<ControllerStatus>::create(name.name, kPeriod);
  EXPECT_EQ(ch.read(t0 + 500 * kMs).writer, WriterView::none) << "not looked for again within the second";
  v = ch.read(t0 + 1000 * kMs);
  EXPECT_EQ(v.writer, WriterView::none) << "found; nothing written yet";
  EXPECT_NE(ch.reader(), nullptr);
  w.publish(status_at(1, t0 + 1000 * kMs));
  EXPECT_EQ(ch.read(t0 + 1001 * kMs).writer, WriterView::live);
}

}  // namespace
}  // namespace cubed::shm::test
