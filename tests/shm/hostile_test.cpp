// The segment and the channels among hostile or broken neighbours: each attack on the service
// through its shared memory, and what stops it. A foreign write to a seqlock counter costs one
// read, not a permanent odd/even flip; a reader's user can neither resize nor write the segment
// nor hold its writer's lock; whatever squats a name (a FIFO, a link, another user's file) is
// refused at once, with a message naming it; header values that drive a reader's timing are
// range-checked. The tests that switch users need root (CI runs as root) and skip otherwise.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/channel_follower.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/names.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer.hpp>

#include "as_user.hpp"
#include "shm_object.hpp"  // detail::lock_writer (shm/src)
#include "raw_mapping.hpp"
#include "stuck_channel.hpp"
#include "test_names.hpp"
#include "torture.hpp"

namespace cubed::shm::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// A lock directory of the test's own (what RuntimeDirectory= is for the service).
struct LockDir {
  LockDir() {
    char tmpl[] = "/tmp/cubed.locks.XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~LockDir() { fs::remove_all(path); }
  std::string lock_file(const std::string& name) const { return path + name + ".lock"; }
  std::string path;
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SegmentError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string path_of(const std::string& name) { return "/dev/shm" + name; }

// The motor report's follower as the service runs it, keeping the lines it logs.
struct LoggedFollower {
  explicit LoggedFollower(const std::string& name)
      : follower(name, [this](const std::string& e) { std::lock_guard l(m); events.push_back(e); }, 2'000'000) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // its helper has polled by now
  }
  std::vector<std::string> lines() {
    std::lock_guard l(m);
    return events;
  }
  std::mutex m;
  std::vector<std::string> events;
  ChannelFollower<MotorReport> follower;  // last: its helper logs into the two above
};

// The attacks by another user: a child switches to unused numeric uids (root only).
class ShmHostileAsRoot : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "needs root: a child switches to another (unused, numeric) uid";
    base_ = unused_ids(2);
    ASSERT_NE(base_, 0U) << "no two free numeric ids in 62100..63000";
  }
  uid_t other_uid(unsigned k = 0) const { return base_ + k; }  // k < 2

 private:
  uid_t base_ = 0;
};

TEST(ShmHostile, AForeignCounterFlipCostsOneReadNotAPermanentFlip) {
  const ScopedName seg("flip");
  const LockDir locks;
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{1'000'000, 0}, locks.path);
  const SegmentReader r = SegmentReader::open(seg.name);
  w.publish(state_for(1));
  w.publish_stats(Stats{});
  RawMapping raw(seg.name, sizeof(Segment));  // what any process allowed to write could do
  ASSERT_NE(raw.mem, nullptr);
  const std::size_t state_seq = offsetof(Segment, state);  // a Seqlock's counter is its first word
  const std::size_t stats_seq = offsetof(Segment, stats);
  const std::size_t slot_seq = offsetof(Segment, ring) + (6 % kRingCapacity) * sizeof(Seqlock<RingSample>);
  ASSERT_EQ(raw.peek<uint64_t>(state_seq), 2U);
  raw.poke<uint64_t>(state_seq, 3);  // odd: "mid-write"
  raw.poke<uint64_t>(stats_seq, raw.peek<uint64_t>(stats_seq) + 1);
  raw.poke<uint64_t>(slot_seq, 1);

  // The flipped counter costs the reads until the next publish: busy, after the bound, which is
  // time (2 ms of CLOCK_MONOTONIC), not a count of attempts.
  State s{};
  const int64_t t0 = monotonic_ns();
  EXPECT_EQ(r.read_state(s), ReadResult::busy);
  const int64_t busy_ns = monotonic_ns() - t0;
  std::printf("a busy read gave up after %.3f ms (bound %.3f ms)\n", static_cast<double>(busy_ns) * 1e-6,
              static_cast<double>(kDefaultReadBudgetNs) * 1e-6);
  EXPECT_GE(busy_ns, kDefaultReadBudgetNs);
  EXPECT_LT(busy_ns, 250 * kDefaultReadBudgetNs) << "bounded (a loaded machine may preempt the reader)";

  // One publish later every reader is back, and stays back: the writer stores its own counter.
  RingCursor cursor = r.ring_cursor_from(6);
  for (uint64_t seq = 2; seq <= 8; ++seq) {
    w.publish(state_for(seq));
    ASSERT_EQ(r.read_state(s), ReadResult::ok) << "after publish " << seq;
    EXPECT_EQ(s.sample_seq, seq);
    EXPECT_TRUE(consistent(s));
    EXPECT_EQ(raw.peek<uint64_t>(state_seq) % 2, 0U);
  }
  RingSample rs{};
  ASSERT_EQ(cursor.next(rs).status, RingStatus::sample) << "the flipped ring slot, rewritten";
  EXPECT_EQ(rs.state.sample_seq, 6U);
  Stats st{};
  EXPECT_EQ(r.read_stats(st), ReadResult::busy);
  w.publish_stats(Stats{});
  EXPECT_EQ(r.read_stats(st), ReadResult::ok);

  // The same for a channel.
  StuckChannel ch("flip.channel", locks.path);
  ASSERT_NE(ch.raw.mem, nullptr);
  MotorReport m{};
  EXPECT_EQ(ch.reader.read(m, 10'000), ReadResult::busy);
  m.seq = 2;
  ch.writer.publish(m);
  ASSERT_EQ(ch.reader.read(m), ReadResult::ok);
  EXPECT_EQ(m.seq, 2U);
}

TEST(ShmHostile, AReaderHoldingALockOnTheSegmentDoesNotBlockARestart) {
  const ScopedName seg("restart");
  const LockDir locks;
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t writer = fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{1'000'000, 0}, locks.path);
    w.publish(state_for(1));
    (void)!::write(ready[1], "x", 1);
    ::pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  const SegmentReader r = SegmentReader::open(seg.name);
  const uint64_t old_generation = r.header().generation;
  // What a read-only reader can do to the segment itself: take a shared lock (and keep it),
  // and queue for an exclusive one. Neither is the writer's lock any more.
  const int fd = ::shm_open(seg.name.c_str(), O_RDONLY, 0);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_SH | LOCK_NB), 0) << "the kernel allows a lock on a read-only descriptor";
  std::thread queued([&] {
    const int fd2 = ::shm_open(seg.name.c_str(), O_RDONLY, 0);
    (void)::flock(fd2, LOCK_SH);  // granted at once: there is no exclusive holder to wait for
    ::close(fd2);
  });
  queued.join();
  ::kill(writer, SIGKILL);
  ::waitpid(writer, nullptr, 0);

  const int64_t t0 = monotonic_ns();
  SegmentWriter restarted = SegmentWriter::create(seg.name, WriterInfo{1'000'000, 0}, locks.path);
  EXPECT_LT(monotonic_ns() - t0, 1'000'000'000) << "a restart takes no wait on any reader";
  EXPECT_NE(restarted.header().generation, old_generation);
  EXPECT_TRUE(r.generation_changed());
  ::close(fd);
}

// The lock file is only as good as its directory: a second writer started outside its unit (no
// $RUNTIME_DIRECTORY) locks another file. The live first writer's stamp still refuses it.
TEST(ShmHostile, ASecondWriterWithItsLockElsewhereIsRefusedWhileTheFirstLives) {
  const ScopedName seg("elsewhere");
  const LockDir unit_dir, other_dir;
  SegmentWriter first = SegmentWriter::create(seg.name, WriterInfo{}, unit_dir.path);
  const std::string msg = error_of([&] { (void)SegmentWriter::create(seg.name, WriterInfo{}, other_dir.path); });
  EXPECT_THAT(msg, HasSubstr("is in use by a live writer (pid " + std::to_string(::getpid()) + ")"));
  EXPECT_NO_THROW((void)SegmentReader::open(seg.name)) << "the first writer's segment is untouched";
  const ScopedName ch("elsewhere.channel");
  auto channel = ChannelWriter<MotorReport>::create(ch.name, 5'000'000, unit_dir.path);
  EXPECT_THAT(error_of([&] { (void)ChannelWriter<MotorReport>::create(ch.name, 5'000'000, other_dir.path); }),
              HasSubstr("is in use by a live writer"));
}

TEST_F(ShmHostileAsRoot, AReadersUserCanNeitherResizeNorWriteTheSegmentNorOpenItsLock) {
  const uid_t reader_uid = other_uid();
  const ScopedName seg("truncate");
  const LockDir locks;
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{1'000'000, 0}, locks.path);
  w.publish(state_for(1));
  struct stat st {};
  ASSERT_EQ(::stat(path_of(seg.name).c_str(), &st), 0);
  ASSERT_EQ(st.st_mode & 07777, 0640U);
  const std::string lock = locks.lock_file(seg.name);
  // A reader: another user in the segment's group (as cube-balancer is in cubed's).
  const int rc = run_as(reader_uid, st.st_gid, [&] {
    try {
      const SegmentReader r = SegmentReader::open(seg.name);
      State s{};
      if (r.read_state(s) != ReadResult::ok || s.sample_seq != 1) return 10;
    } catch (const SegmentError&) {
      return 11;
    }
    if (::shm_open(seg.name.c_str(), O_RDWR, 0) >= 0 || errno != EACCES) return 12;
    const int fd = ::shm_open(seg.name.c_str(), O_RDONLY, 0);
    if (fd < 0) return 13;
    if (::ftruncate(fd, 0) == 0 || ::ftruncate(fd, 1 << 20) == 0) return 14;
    if (::mmap(nullptr, sizeof(Segment), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0) != MAP_FAILED) return 15;
    void* ro = ::mmap(nullptr, sizeof(Segment), PROT_READ, MAP_SHARED, fd, 0);
    if (ro == MAP_FAILED || ::mprotect(ro, 4096, PROT_READ | PROT_WRITE) == 0) return 16;
    if (::shm_unlink(seg.name.c_str()) == 0) return 17;
    if (::open(lock.c_str(), O_RDONLY) >= 0) return 18;  // so it cannot flock the writer's lock
    return 0;
  });
  EXPECT_EQ(rc, 0) << "10/11 the reader could not read, 12 opened read-write, 13 not read-only, 14 ftruncate "
                      "worked, 15 a writable mapping, 16 mprotect to write, 17 unlinked it, 18 opened the lock";
  ASSERT_EQ(::stat(path_of(seg.name).c_str(), &st), 0);
  EXPECT_EQ(static_cast<std::size_t>(st.st_size), sizeof(Segment)) << "the segment keeps its size";
  const SegmentReader r = SegmentReader::open(seg.name);
  w.publish(state_for(2));
  State s{};
  ASSERT_EQ(r.read_state(s), ReadResult::ok);
  EXPECT_EQ(s.sample_seq, 2U);
}

TEST(ShmHostile, AFifoAtTheNameIsRefusedAtOnceNamingIt) {
  const ScopedName seg("fifo");
  const LockDir locks;
  ASSERT_EQ(::mkfifo(path_of(seg.name).c_str(), 0666), 0);
  const int64_t t0 = monotonic_ns();
  const std::string reader = error_of([&] { (void)SegmentReader::open(seg.name); });
  const std::string writer = error_of([&] { (void)SegmentWriter::create(seg.name, WriterInfo{}, locks.path); });
  const std::string channel = error_of([&] { (void)ChannelReader<MotorReport>::open(seg.name); });
  EXPECT_LT(monotonic_ns() - t0, 1'000'000'000) << "nothing waits for a FIFO's other end";
  for (const std::string& msg : {reader, writer, channel}) {
    EXPECT_THAT(msg, HasSubstr("is a FIFO (" + path_of(seg.name) + ")"));
    EXPECT_THAT(msg, HasSubstr("remove it (`sudo rm " + path_of(seg.name) + "`)"));
  }
  // The motor report's follower: absent, and says why once.
  LoggedFollower f(seg.name);
  MotorReport rep{};
  EXPECT_EQ(f.follower.read(rep), FollowResult::absent);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::vector<std::string> events = f.lines();
  ASSERT_EQ(events.size(), 1U) << "told once, not every poll";
  EXPECT_THAT(events.front(), HasSubstr("refused: "));
  EXPECT_THAT(events.front(), HasSubstr("is a FIFO"));
}

// A writer creates its channel, then sizes and fills it: a follower polling in between sees
// size 0 or magic 0. That is a writer starting, not a refusal for the log, unless it stays so
// (a writer that died creating it): then it is told once, and the writer's restart is followed.
TEST(ShmHostile, AChannelCaughtWhileItsWriterCreatesItIsToldOnlyWhenItStaysUnfinished) {
  const ScopedName seg("unfinished");
  const int fd = ::shm_open(seg.name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0640);
  ASSERT_GE(fd, 0);
  ::close(fd);  // size 0: created, not yet sized
  LoggedFollower f(seg.name);
  MotorReport rep{};
  // Read as the loop does, every cycle: each read hands the absent channel back to the helper.
  const auto read_for = [&](std::chrono::nanoseconds d) {
    const int64_t end = monotonic_ns() + d.count();
    while (monotonic_ns() < end) {
      EXPECT_EQ(f.follower.read(rep), FollowResult::absent);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  };
  read_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(f.lines().empty()) << "a writer starting is not refused: " << f.lines().front();

  read_for(ChannelFollower<MotorReport>::kUnfinishedGrace);
  std::vector<std::string> events = f.lines();
  ASSERT_EQ(events.size(), 1U) << "told once when it stays unfinished";
  EXPECT_THAT(events.front(), HasSubstr("refused: "));
  EXPECT_THAT(events.front(), HasSubstr("size is 0 bytes"));

  // The restarted writer replaces the leftover (no live lock holder) and is followed.
  auto writer = ChannelWriter<MotorReport>::create(seg.name, 5'000'000);
  MotorReport fourth{};
  fourth.seq = 4;
  writer.publish(fourth);
  const int64_t give_up = monotonic_ns() + 5'000'000'000;
  while (f.follower.read(rep) != FollowResult::ok && monotonic_ns() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(rep.seq, 4U);
  events = f.lines();
  ASSERT_EQ(events.size(), 2U);
  EXPECT_THAT(events.back(), HasSubstr("following " + seg.name));
}

TEST(ShmHostile, ASymbolicLinkAtTheNameIsNotFollowed) {
  const ScopedName target("link.target");
  const ScopedName seg("link");
  const LockDir locks;
  SegmentWriter real = SegmentWriter::create(target.name, WriterInfo{}, locks.path);
  ASSERT_EQ(::symlink(path_of(target.name).c_str(), path_of(seg.name).c_str()), 0);
  EXPECT_THAT(error_of([&] { (void)SegmentReader::open(seg.name); }), HasSubstr("is a symbolic link"));
  EXPECT_THAT(error_of([&] { (void)SegmentWriter::create(seg.name, WriterInfo{}, locks.path); }),
              HasSubstr("is a symbolic link"));
  EXPECT_NO_THROW((void)SegmentReader::open(target.name)) << "the link's target is untouched";
}

TEST(ShmHostile, AnObjectWritableByOthersThanItsOwnerIsNotTrusted) {
  const ScopedName seg("groupwritable");
  const LockDir locks;
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{}, locks.path);
  ASSERT_EQ(::chmod(path_of(seg.name).c_str(), 0660), 0);
  EXPECT_THAT(error_of([&] { (void)SegmentReader::open(seg.name); }),
              HasSubstr("is mode 0660: writable by others than its owner, expected 0640"));
}

// What another user leaves under the name: a file, or a whole valid segment or channel.
TEST_F(ShmHostileAsRoot, AnotherUsersObjectAtTheNameIsRefusedByReadersAndWriters) {
  const uid_t squatter = other_uid(0);
  const uid_t service = other_uid(1);  // a writer that is not root: it could not even remove it
  const ScopedName seg("foreign");
  const int fd = ::shm_open(seg.name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, sizeof(Segment)), 0);
  ASSERT_EQ(::fchown(fd, squatter, squatter), 0);
  ::close(fd);
  const std::string owned = "is owned by uid " + std::to_string(squatter);
  EXPECT_THAT(error_of([&] { (void)SegmentReader::open(seg.name); }), HasSubstr(owned));
  EXPECT_THAT(error_of([&] { (void)ChannelReader<MotorReport>::open(seg.name); }), HasSubstr(owned));
  const LockDir locks;
  const std::string as_root = error_of([&] { (void)SegmentWriter::create(seg.name, WriterInfo{}, locks.path); });
  EXPECT_THAT(as_root, HasSubstr("exists and is owned by uid " + std::to_string(squatter)));
  EXPECT_THAT(as_root, HasSubstr(path_of(seg.name)));

  const LockDir service_locks;
  ASSERT_EQ(::chown(service_locks.path.c_str(), service, service), 0);
  const int rc = run_as(service, service, [&] {
    const std::string msg = error_of([&] { (void)SegmentWriter::create(seg.name, WriterInfo{}, service_locks.path); });
    std::printf("a writer of uid %u: %s\n", static_cast<unsigned>(service), msg.c_str());
    if (msg.find("exists and is owned by uid " + std::to_string(squatter)) == std::string::npos) return 1;
    if (msg.find("at the same moment") != std::string::npos) return 2;  // the old misleading race
    return 0;
  });
  EXPECT_EQ(rc, 0) << "1 not named as another user's, 2 reported as a race";
}

TEST_F(ShmHostileAsRoot, TheMotorReportFollowerIgnoresAChannelOfAnUntrustedUser) {
  const uid_t other = other_uid();
  const ScopedName ch("foreign.motor");
  const LockDir locks;
  ASSERT_EQ(::chown(locks.path.c_str(), other, other), 0);
  // A valid channel, with a plausible report, left by a process of another user.
  const int rc = run_as(other, other, [&] {
    try {
      auto w = ChannelWriter<MotorReport>::create(ch.name, 5'000'000, locks.path);
      MotorReport m{};
      m.seq = 1;
      m.time_ns = monotonic_ns();
      m.wheel_speed_rad_s = 300.0;
      w.publish(m);
      _exit(0);  // alive as far as its segment tells: no destructor unlinks it
    } catch (const SegmentError&) {
      return 1;
    }
  });
  ASSERT_EQ(rc, 0);
  LoggedFollower f(ch.name);
  MotorReport rep{};
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(f.follower.read(rep), FollowResult::absent);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const std::vector<std::string> events = f.lines();
  ASSERT_FALSE(events.empty());
  EXPECT_THAT(events.front(), HasSubstr("owned by uid " + std::to_string(other)));
  // Named as the writer's user, the same channel is trusted.
  const auto trusted = ChannelReader<MotorReport>::open(ch.name, std::to_string(other));
  ASSERT_EQ(trusted.read(rep), ReadResult::ok);
  EXPECT_EQ(rep.wheel_speed_rad_s, 300.0);
}

TEST(ShmHostile, HeaderValuesThatDriveAReadersTimingAreRangeChecked) {
  const ScopedName seg("ranges");
  const LockDir locks;
  SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{}, locks.path);
  RawMapping raw(seg.name, sizeof(Segment));
  ASSERT_NE(raw.mem, nullptr);
  const int64_t period = w.header().period_ns;
  for (const int64_t bad : {int64_t{0}, int64_t{-5'000'000}, kMaxPeriodNs + 1, std::numeric_limits<int64_t>::max()}) {
    raw.poke(offsetof(Header, period_ns), bad);
    EXPECT_THAT(error_of([&] { (void)SegmentReader::open(seg.name); }),
                HasSubstr("period_ns is " + std::to_string(bad) + ", expected"));
  }
  raw.poke(offsetof(Header, period_ns), period);
  raw.poke(offsetof(Header, writer_pid), int64_t{0});
  EXPECT_THAT(error_of([&] { (void)SegmentReader::open(seg.name); }), HasSubstr("writer_pid is 0, expected 1.."));
  raw.poke(offsetof(Header, writer_pid), int64_t{::getpid()});
  raw.poke(offsetof(Header, writer_state), uint32_t{77});
  EXPECT_THAT(error_of([&] { (void)SegmentReader::open(seg.name); }), HasSubstr("writer_state is 77"));
  raw.poke(offsetof(Header, writer_state), static_cast<uint32_t>(WriterState::starting));
  const SegmentReader r = SegmentReader::open(seg.name);
  EXPECT_EQ(r.period_ns(), period);
  // A writer cannot stamp one either.
  const ScopedName other("ranges.writer");
  EXPECT_THAT(error_of([&] { (void)SegmentWriter::create(other.name, WriterInfo{0, 0}, locks.path); }),
              HasSubstr("period_ns is 0"));
}

// A writer that ends cleanly leaves no lock file; one killed leaves it, and the next takes it.
// Writers starting and ending under the same name never hold it two at a time, though each
// clean end removes the file another may just have opened (lock_writer's check).
TEST(ShmHostile, ACleanEndRemovesTheLockFileAndWritersNeverOverlap) {
  const LockDir locks;
  const ScopedName seg("lockfile");
  {
    SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{}, locks.path);
    EXPECT_TRUE(fs::exists(locks.lock_file(seg.name)));
  }
  EXPECT_FALSE(fs::exists(locks.lock_file(seg.name))) << "a clean end removes it";

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      SegmentWriter w = SegmentWriter::create(seg.name, WriterInfo{}, locks.path);
      ::raise(SIGKILL);
    } catch (...) {
    }
    ::_exit(3);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child wrote the segment and was killed";
  EXPECT_TRUE(fs::exists(locks.lock_file(seg.name))) << "nobody removed it";
  { EXPECT_NO_THROW((void)SegmentWriter::create(seg.name, WriterInfo{}, locks.path)) << "a dead writer's lock"; }

  // The lock alone (detail::lock_writer, what both writers take first): threads that take it,
  // hold it briefly and release it, each end removing the file, while the others keep trying.
  const ScopedName chan("lockrace");
  std::atomic<int> holders{0}, most{0}, held{0};
  const auto writer = [&] {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(800);
    while (std::chrono::steady_clock::now() < until) {
      try {
        const LockFile lock = detail::lock_writer(chan.name, locks.path, "the test");
        const int now = ++holders;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        ++held;
        std::this_thread::sleep_for(std::chrono::microseconds(500));  // others try meanwhile
        --holders;
      } catch (const SegmentError&) {
        // held by another thread: as it must be
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) threads.emplace_back(writer);
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(most.load(), 1) << "two writers held the lock at once";
  EXPECT_GT(held.load(), 10) << "the writers took turns";
  EXPECT_FALSE(fs::exists(locks.lock_file(chan.name)));
}

TEST(ShmHostile, NamesAreCheckedAgainstNameMaxWithTheLockFileIncluded) {
  const LockDir locks;
  const std::string longest = "/" + std::string(kMaxNameChars, 'n');
  ASSERT_TRUE(valid_name(longest));
  EXPECT_FALSE(valid_name(longest + "x"));
  {
    SegmentWriter w = SegmentWriter::create(longest, WriterInfo{}, locks.path);
    EXPECT_TRUE(fs::exists(locks.lock_file(longest)));
    EXPECT_NO_THROW((void)SegmentReader::open(longest));
  }
  EXPECT_THAT(error_of([&] { (void)SegmentWriter::create(longest + ".motor", WriterInfo{}, locks.path); }),
              HasSubstr("invalid name (" + std::to_string(longest.size() + 6) + " characters)"));
  EXPECT_THROW(ChannelFollower<MotorReport>(longest + ".motor"), SegmentError) << "not silently absent";
}

}  // namespace
}  // namespace cubed::shm::test
