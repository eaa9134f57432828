// A late writer or a lost one: SegmentReader::check_writer against a real writer process
// (forked), alive, stopped by SIGSTOP (still alive: merely late), killed (a zombie until
// reaped: gone), reaped (gone), and a clean shutdown (stopped). The pid-reuse check by start
// time on a process identified earlier.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <thread>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/motor_messages.hpp>
#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer.hpp>
#include <cubed/shm/writer_process.hpp>

#include "raw_mapping.hpp"
#include "test_names.hpp"

namespace cubed::shm::test {
namespace {

constexpr int64_t kPeriod = 5'000'000;

// A child that creates the segment, publishes one sample, and then sleeps (or stops cleanly
// when told to by SIGTERM).
pid_t spawn_writer(const std::string& name) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    SegmentWriter w = SegmentWriter::create(name, WriterInfo{kPeriod, 0});
    State s{};
    s.sample_seq = 1;
    w.publish(s);
    w.set_running();
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigprocmask(SIG_BLOCK, &set, nullptr);
    int sig = 0;
    sigwait(&set, &sig);
    w.mark_stopped();
    ::pause();  // stays alive, its segment marked stopped
    _exit(0);
  }
  return pid;
}

SegmentReader open_when_there(const std::string& name) {
  for (int i = 0;; ++i) {
    try {
      SegmentReader r = SegmentReader::open(name);
      if (r.writer_state() == WriterState::running) return r;
    } catch (const SegmentError&) {
      if (i > 500) throw;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(WriterCheck, AliveStoppedBySignalStillAliveKilledAndReapedGone) {
  const ScopedName name("writer_check");
  const pid_t child = spawn_writer(name.name);
  ASSERT_GT(child, 0);
  SegmentReader reader = open_when_there(name.name);
  ASSERT_EQ(reader.header().writer_pid, child);
  EXPECT_EQ(reader.check_writer(), WriterCheck::alive);

  ::kill(child, SIGSTOP);  // a debugger, or a writer starved of CPU: late, not lost
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, WUNTRACED), child);
  ASSERT_TRUE(WIFSTOPPED(status));
  EXPECT_EQ(reader.check_writer(), WriterCheck::alive);

  ::kill(child, SIGKILL);
  // Not reaped yet: a zombie (state Z) is no writer.
  for (int i = 0; i < 200 && check_process(identify_process(child)) != ProcessCheck::gone; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(reader.check_writer(), WriterCheck::gone) << "a killed writer, not yet reaped";
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_EQ(reader.check_writer(), WriterCheck::gone) << "a killed writer, reaped";
}

// The writer died before this reader opened its segment, and its pid now belongs to a process
// started later. Identified at open, that process would pass for the writer for ever; it has
// not lived since the segment was created, so it is not its writer.
TEST(WriterCheck, APidReusedBeforeTheReaderOpenedIsGone) {
  const ScopedName name("writer_reused");
  SegmentWriter w = SegmentWriter::create(name.name, WriterInfo{kPeriod, 0});
  w.set_running();
  const ScopedName ch("writer_reused.channel");
  auto cw = ChannelWriter<MotorReport>::create(ch.name, kPeriod);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // /proc's start time counts clock ticks
  const pid_t impostor = ::fork();
  ASSERT_GE(impostor, 0);
  if (impostor == 0) {
    ::pause();
    _exit(0);
  }
  RawMapping raw(name.name, sizeof(Segment));  // the header as a dead writer's pid reused leaves it
  ASSERT_NE(raw.mem, nullptr);
  raw.poke<int64_t>(offsetof(Header, writer_pid), impostor);
  RawMapping craw(ch.name, sizeof(ChannelSegment<MotorReport>));
  ASSERT_NE(craw.mem, nullptr);
  craw.poke<int64_t>(offsetof(ChannelHeader, writer_pid), impostor);

  const SegmentReader reader = SegmentReader::open(name.name);
  EXPECT_EQ(check_process(identify_process(impostor)), ProcessCheck::alive) << "the impostor lives";
  EXPECT_EQ(reader.check_writer(), WriterCheck::gone);
  const auto channel = ChannelReader<MotorReport>::open(ch.name);
  EXPECT_EQ(channel.check_writer(), WriterCheck::gone);
  ::kill(impostor, SIGKILL);
  ::waitpid(impostor, nullptr, 0);
}

TEST(WriterCheck, ACleanShutdownIsStopped) {
  const ScopedName name("writer_stopped");
  const pid_t child = spawn_writer(name.name);
  ASSERT_GT(child, 0);
  SegmentReader reader = open_when_there(name.name);
  ::kill(child, SIGTERM);
  for (int i = 0; i < 500 && reader.writer_state() != WriterState::stopped; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(reader.check_writer(), WriterCheck::stopped) << "the process lives on, its segment says stopped";
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
}

TEST(WriterCheck, AReusedPidIsAnotherProcess) {
  const ProcessIdentity self = identify_process(::getpid());
  ASSERT_NE(self.start_time, 0u) << "/proc/self/stat gave no start time";
  EXPECT_EQ(check_process(self), ProcessCheck::alive);
  ProcessIdentity other = self;
  other.start_time += 1;  // the same pid, started at another time: not the process we knew
  EXPECT_EQ(check_process(other), ProcessCheck::gone);
  EXPECT_EQ(check_process(ProcessIdentity{0, 0}), ProcessCheck::gone);
  EXPECT_EQ(check_process(ProcessIdentity{-1, 0}), ProcessCheck::gone);
}

}  // namespace
}  // namespace cubed::shm::test
