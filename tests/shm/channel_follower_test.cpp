// ChannelFollower: a real-time reader that never opens anything itself. It finds a channel
// created after it, follows a writer that stopped and came back (a new generation), survives a
// reopen request, and the hand-over between its helper and the reading thread is race-free
// (this test carries the concurrency label: make test runs it under ThreadSanitizer too).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <boost/interprocess/mapped_region.hpp>
#include <boost/interprocess/shared_memory_object.hpp>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/channel_follower.hpp>
#include <cubed/shm/motor_messages.hpp>

#include "test_names.hpp"

namespace cubed::shm::test {
namespace {

constexpr int64_t kFastPollNs = 1'000'000;

MotorReport report(uint64_t seq) {
  MotorReport r{};
  r.seq = seq;
  r.time_ns = static_cast<int64_t>(seq) * 7;
  r.wheel_speed_rad_s = static_cast<double>(seq) * 0.5;
  r.applied_torque_nm = -static_cast<double>(seq) * 1e-3;
  return r;
}

// Reads until `accept` holds for an ok read or 5 s passed; the last result is returned.
template <class Accept>
FollowResult read_until(ChannelFollower<MotorReport>& f, MotorReport& out, Accept accept) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  FollowResult r = FollowResult::absent;
  while (std::chrono::steady_clock::now() < give_up) {
    r = f.read(out);
    if (r == FollowResult::ok && accept(out)) return r;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return r;
}

TEST(ChannelFollower, FindsAChannelCreatedAfterIt) {
  const ScopedName name("follower_late");
  std::mutex m;
  std::vector<std::string> events;
  ChannelFollower<MotorReport> follower(
      name.name, [&](const std::string& e) { std::lock_guard l(m); events.push_back(e); }, kFastPollNs);
  MotorReport out{};
  EXPECT_EQ(follower.read(out), FollowResult::absent);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(follower.read(out), FollowResult::absent) << "nothing to follow yet";

  auto writer = ChannelWriter<MotorReport>::create(name.name, 5'000'000);
  writer.publish(report(3));
  ASSERT_EQ(read_until(follower, out, [](const MotorReport& r) { return r.seq == 3; }), FollowResult::ok);
  EXPECT_EQ(out.time_ns, 21);
  EXPECT_EQ(out.applied_torque_nm, -3e-3);
  std::lock_guard l(m);
  ASSERT_FALSE(events.empty());
  EXPECT_NE(events.front().find("following " + name.name), std::string::npos) << events.front();
}

TEST(ChannelFollower, FollowsAWriterThatStoppedAndCameBack) {
  const ScopedName name("follower_restart");
  ChannelFollower<MotorReport> follower(name.name, {}, kFastPollNs);
  MotorReport out{};
  {
    auto first = ChannelWriter<MotorReport>::create(name.name, 5'000'000);
    first.publish(report(1));
    ASSERT_EQ(read_until(follower, out, [](const MotorReport& r) { return r.seq == 1; }), FollowResult::ok);
  }  // stopped and unlinked
  const FollowResult after_stop = follower.read(out);
  EXPECT_TRUE(after_stop == FollowResult::stopped || after_stop == FollowResult::absent)
      << static_cast<int>(after_stop);
  auto second = ChannelWriter<MotorReport>::create(name.name, 5'000'000);
  second.publish(report(100));
  ASSERT_EQ(read_until(follower, out, [](const MotorReport& r) { return r.seq == 100; }), FollowResult::ok)
      << "the new generation was not found";
}

TEST(ChannelFollower, ReopenOnAQuietChannelComesBackToTheSameWriter) {
  const ScopedName name("follower_reopen");
  auto writer = ChannelWriter<MotorReport>::create(name.name, 5'000'000);
  writer.publish(report(9));
  ChannelFollower<MotorReport> follower(name.name, {}, kFastPollNs);
  MotorReport out{};
  ASSERT_EQ(read_until(follower, out, [](const MotorReport& r) { return r.seq == 9; }), FollowResult::ok);
  follower.reopen();
  EXPECT_EQ(follower.read(out), FollowResult::absent) << "the helper holds the reader after a reopen";
  writer.publish(report(10));
  EXPECT_EQ(read_until(follower, out, [](const MotorReport& r) { return r.seq == 10; }), FollowResult::ok);
}

// A writer killed in the middle of a write leaves its channel mid-write for ever; its restart
// replaces the segment under the same name. The follower must find the new one by itself.
TEST(ChannelFollower, FindsTheRestartedWriterOfAChannelLeftMidWrite) {
  const ScopedName name("follower_dead_mid_write");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto writer = ChannelWriter<MotorReport>::create(name.name, 5'000'000);
    writer.publish(report(5));
    // Die inside a store: the seqlock counter odd, as kill -9 between its two stores leaves it.
    boost::interprocess::shared_memory_object shm(boost::interprocess::open_only, name.name.c_str(),
                                                  boost::interprocess::read_write);
    boost::interprocess::mapped_region region(shm, boost::interprocess::read_write);
    auto* seg = static_cast<ChannelSegment<MotorReport>*>(region.get_address());
    auto* counter = reinterpret_cast<std::atomic<uint64_t>*>(&seg->slot);
    counter->store(counter->load() + 1);
    ::_exit(0);  // no destructor: the segment stays, mid-write
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);

  ChannelFollower<MotorReport> follower(name.name, {}, kFastPollNs);
  MotorReport out{};
  FollowResult r = FollowResult::absent;
  for (int i = 0; i < 2000 && r != FollowResult::busy; ++i) {
    r = follower.read(out);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_EQ(r, FollowResult::busy) << "the dead writer's channel reads busy";
  auto restarted = ChannelWriter<MotorReport>::create(name.name, 5'000'000);  // replaces the leftover
  restarted.publish(report(6));
  EXPECT_EQ(read_until(follower, out, [](const MotorReport& m) { return m.seq == 6; }), FollowResult::ok)
      << "still reading the dead writer's segment";
}

// A writer thread publishes as fast as it can while the reading thread reads and requests
// reopens: every ok read is one whole message (its fields agree), and seq never goes back.
TEST(ChannelFollower, ConcurrentReadsAreWholeMessagesAndInOrder) {
  const ScopedName name("follower_race");
  auto writer = ChannelWriter<MotorReport>::create(name.name, 5'000'000);
  writer.publish(report(1));
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    for (uint64_t seq = 2; !stop.load(std::memory_order_relaxed); ++seq) writer.publish(report(seq));
  });
  ChannelFollower<MotorReport> follower(name.name, {}, kFastPollNs);
  uint64_t ok = 0, torn = 0, backwards = 0, last_seq = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  for (uint64_t i = 0; std::chrono::steady_clock::now() < until; ++i) {
    MotorReport r{};
    if (follower.read(r) == FollowResult::ok) {
      ++ok;
      const MotorReport expect = report(r.seq);
      if (r.time_ns != expect.time_ns || r.wheel_speed_rad_s != expect.wheel_speed_rad_s ||
          r.applied_torque_nm != expect.applied_torque_nm)
        ++torn;
      if (r.seq < last_seq) ++backwards;
      last_seq = r.seq;
    }
    if (i % 5000 == 4999) follower.reopen();
  }
  stop.store(true);
  publisher.join();
  EXPECT_GT(ok, 100u);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
}

}  // namespace
}  // namespace cubed::shm::test
