// Exit status for scripts and health checks (cubestat --help, EXIT STATUS): 0 healthy,
// 1 stale or faulted, 2 usage or segment errors, with a message that names the segment.
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <cstddef>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

using namespace std::chrono_literals;

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

TEST(CubestatExit, HealthyIsZero) {
  const FixedSegment seg("healthy");
  const Output o = run({"--shm", seg.name, "--once"});
  EXPECT_EQ(o.exit_status, 0) << o.out << o.err;
  EXPECT_TRUE(contains(o.out, " ok ")) << o.out;
}

TEST(CubestatExit, MissingSegmentIsTwoAndNamesIt) {
  const std::string name = unique_name("missing");
  boost::interprocess::shared_memory_object::remove(name.c_str());
  for (const auto& mode : std::vector<std::vector<std::string>>{{"--once"}, {"--once", "--json"}, {"1", "1"}, {"--hist"}}) {
    std::vector<std::string> args{"--shm", name};
    args.insert(args.end(), mode.begin(), mode.end());
    const Output o = run(args);
    EXPECT_EQ(o.exit_status, 2);
    EXPECT_EQ(o.out, "");
    EXPECT_TRUE(contains(o.err, "cubestat: ")) << o.err;
    EXPECT_TRUE(contains(o.err, name)) << o.err;
    EXPECT_TRUE(contains(o.err, "is cubed running?")) << o.err;
    // One line of error; what follows only lists the cubed segments that do exist.
    const std::string first = o.err.substr(0, o.err.find('\n'));
    EXPECT_TRUE(contains(first, name) && contains(first, "is cubed running?")) << o.err;
    std::istringstream rest(o.err.substr(first.size() + 1));
    for (std::string line; std::getline(rest, line);) {
      EXPECT_TRUE(contains(line, "cubestat: a cubed segment exists: ") || contains(line, "cubestat: no cubed segment") ||
                  contains(line, " more in /dev/shm"))
          << line;
    }
  }
}

// The writer published, then stopped publishing (hangs) without marking itself stopped.
TEST(CubestatExit, StaleIsOne) {
  FixedSegment seg("stale", /*period_ns=*/kGrid, /*samples=*/10);
  seg.writer.publish(fixed_state(11, shm::monotonic_ns()));  // fresh, then nothing for > 2 periods
  std::this_thread::sleep_for(50ms);
  const Output o = run({"--shm", seg.name, "--once", "--json"});
  EXPECT_EQ(o.exit_status, 1) << o.out << o.err;
  EXPECT_TRUE(contains(o.out, "\"stale\":true")) << o.out;
  EXPECT_TRUE(contains(o.out, "\"verdict\":\"STALE\"")) << o.out;
}

TEST(CubestatExit, FaultedStateIsOne) {
  const FixedSegment seg("faulted", kHour, 400, shm::kSensor1Ok | shm::kImplausible);  // not kValid
  const Output o = run({"--shm", seg.name, "--once"});
  EXPECT_EQ(o.exit_status, 1) << o.out << o.err;
  EXPECT_TRUE(contains(o.out, " 1I      INVALID ")) << o.out;
}

// `n` more samples on the segment's grid after its 400, every `polled_every`-th one polled (E).
void publish_after(FixedSegment& seg, uint64_t n, uint64_t polled_every) {
  for (uint64_t seq = 401; seq <= 400 + n; ++seq) {
    const uint32_t status = seq % polled_every == 0 ? kHealthy | shm::kEdgeMissed : kHealthy;
    publish_sample(seg.writer, seq, seg.first_edge_ns + static_cast<int64_t>(seq - 1) * kGrid, status);
  }
}

// A data-ready line that never fires: cubed polls on its own clock and every sample is valid,
// with E. That is not healthy: the bring-up check must fail, and say why.
TEST(CubestatExit, SamplesWithoutDataReadyEdgesAreOneAndSaySo) {
  FixedSegment seg("polled");
  publish_after(seg, 40, 1);
  const Output o = run({"--shm", seg.name, "--once"});
  EXPECT_EQ(o.exit_status, 1) << o.out << o.err;
  EXPECT_TRUE(contains(o.out, "POLLED")) << o.out;
  const Output j = run({"--shm", seg.name, "--once", "--json"});
  EXPECT_EQ(j.exit_status, 1) << j.out << j.err;
  EXPECT_TRUE(contains(j.out, "\"verdict\":\"POLLED\"")) << j.out;
  EXPECT_TRUE(contains(j.out, "\"recent\":{\"samples\":40,\"polled\":40}")) << j.out;
}

// An edge lost now and then (the loop polls that one and goes on) stays healthy.
TEST(CubestatExit, AnEdgeLostNowAndThenIsHealthy) {
  FixedSegment seg("onelost");
  publish_after(seg, 40, 10);
  const Output j = run({"--shm", seg.name, "--once", "--json"});
  EXPECT_EQ(j.exit_status, 0) << j.out << j.err;
  EXPECT_TRUE(contains(j.out, "\"verdict\":\"ok\"")) << j.out;
  EXPECT_TRUE(contains(j.out, "\"recent\":{\"samples\":40,\"polled\":4}")) << j.out;
}

TEST(CubestatExit, StoppedWriterIsOne) {
  FixedSegment seg("stopped");
  seg.writer.mark_stopped();
  const Output o = run({"--shm", seg.name, "--once"});
  EXPECT_EQ(o.exit_status, 1) << o.out << o.err;
  EXPECT_TRUE(contains(o.out, "STOPPED")) << o.out;
}

TEST(CubestatExit, NoSampleYetIsOne) {
  const FixedSegment seg("starting", kHour, /*samples=*/0);
  const Output o = run({"--shm", seg.name, "--once"});
  EXPECT_EQ(o.exit_status, 1) << o.out << o.err;
  EXPECT_TRUE(contains(o.out, "STARTING")) << o.out;
}

// A segment of another ABI version: crafted by writing the header of a live writer's
// segment through a raw read-write mapping, as the shm tests do.
TEST(CubestatExit, AbiMismatchIsTwo) {
  const FixedSegment seg("abi");
  const int fd = ::shm_open(seg.name.c_str(), O_RDWR, 0);
  ASSERT_GE(fd, 0);
  void* mem = ::mmap(nullptr, sizeof(shm::Header), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  ASSERT_NE(mem, MAP_FAILED);
  auto* version = reinterpret_cast<uint32_t*>(static_cast<char*>(mem) + offsetof(shm::Header, abi_version));
  *version = 99;
  const Output o = run({"--shm", seg.name, "--once"});
  *version = shm::kAbiVersion;
  ::munmap(mem, sizeof(shm::Header));
  EXPECT_EQ(o.exit_status, 2) << o.out << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_TRUE(contains(o.err, seg.name)) << o.err;
  EXPECT_TRUE(contains(o.err, "ABI version is 99, expected " + std::to_string(shm::kAbiVersion))) << o.err;
  EXPECT_TRUE(contains(o.err, "install matching versions")) << o.err;
}

TEST(CubestatExit, UsageErrorsAreTwo) {
  const FixedSegment seg("usage");
  for (const auto& args : std::vector<std::vector<std::string>>{{"--bogus"},
                                                                {"0"},
                                                                {"1", "2", "3"},
                                                                {"--once", "--watch"},
                                                                {"--duration", "3"},
                                                                {"--once", "1"},
                                                                {"--window", "-1"}}) {
    std::vector<std::string> a{"--shm", seg.name};
    a.insert(a.end(), args.begin(), args.end());
    const Output o = run(a);
    EXPECT_EQ(o.exit_status, 2) << args[0];
    EXPECT_TRUE(contains(o.err, "cubestat --help")) << o.err;
  }
}

// Seconds become int64 nanoseconds: inf, NaN and values whose nanoseconds do not fit (or that
// would make a loop spin) are refused before anything runs, naming the flag. A short timeout:
// a value let through would record or sleep (nearly) for ever.
TEST(CubestatExit, NonFiniteOrOutOfRangeSecondsAreRefusedNamingTheFlag) {
  const FixedSegment seg("seconds");
  const std::string csv = "/tmp/cubestat.seconds." + std::to_string(::getpid()) + ".csv";
  struct Case {
    std::vector<std::string> args;
    std::string flag, value;
  };
  const std::vector<Case> cases = {
      {{"--record", csv, "--duration", "inf"}, "--duration", "inf"},
      {{"--record", csv, "--duration", "nan"}, "--duration", "nan"},
      {{"--record", csv, "--duration", "1e300"}, "--duration", "1e300"},
      {{"--record", csv, "--duration", "1e-300"}, "--duration", "1e-300"},
      {{"--record", csv, "--samples", "1", "--poll", "inf"}, "--poll", "inf"},
      {{"--record", csv, "--samples", "1", "--poll", "-inf"}, "--poll", "-inf"},
      {{"--channels", "--once", "--poll", "1e20"}, "--poll", "1e20"},
      {{"--once", "--window", "inf"}, "--window", "inf"},
      {{"inf", "2"}, "interval", "inf"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> a{"--shm", seg.name};
    a.insert(a.end(), c.args.begin(), c.args.end());
    const Output o = run(a, 5'000);
    SCOPED_TRACE(c.flag + " " + c.value);
    EXPECT_EQ(o.exit_status, 2) << o.out << o.err;
    EXPECT_EQ(o.out, "");
    EXPECT_TRUE(contains(o.err, "cubestat: " + c.flag + ": expected a finite number of seconds")) << o.err;
    EXPECT_TRUE(contains(o.err, "got " + c.value)) << o.err;
    EXPECT_TRUE(contains(o.err, "cubestat --help")) << o.err;
  }
  ::unlink(csv.c_str());
}

TEST(CubestatExit, HelpIsZeroAndDocumentsExitStatusAndLetters) {
  const Output o = run({"--help"});
  EXPECT_EQ(o.exit_status, 0);
  for (const char* s : {"EXIT STATUS", "STATUS LETTERS", "COLUMNS", "EXAMPLES", "cubestat 1 10", "--record", "--watch",
                        "D  0x0800", "V  0x0001", "worst"})
    EXPECT_TRUE(contains(o.out, s)) << s;
}

// Interval mode exits with the worst status seen: one faulted sample mid-run makes it 1
// although the last line is healthy again.
TEST(CubestatExit, IntervalModeReportsTheWorstLine) {
  FixedSegment seg("worst");
  Child c({"--shm", seg.name, "0.3", "8"});
  ASSERT_TRUE(c.wait_for_stdout(" ok ", 10'000));  // the first line, healthy
  seg.writer.publish(fixed_state(401, shm::monotonic_ns(), shm::kSensor1Ok));
  ASSERT_TRUE(c.wait_for_stdout("INVALID", 10'000));
  seg.writer.publish(fixed_state(402, shm::monotonic_ns()));
  const Output o = c.finish();
  EXPECT_EQ(o.exit_status, 1) << o.out;
  EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 9) << "header and 8 lines: " << o.out;
  const std::size_t last = o.out.rfind('\n', o.out.size() - 2);
  EXPECT_TRUE(contains(o.out.substr(last), " ok ")) << "last line healthy again: " << o.out;
}

// The service restarts under the same name: the running monitor switches to the new
// segment (its first lines after the switch show the new writer's samples), and the run's
// exit status still remembers the STOPPED line in between.
TEST(CubestatExit, IntervalModeFollowsAWriterRestart) {
  auto first = std::make_unique<FixedSegment>("restart");
  const std::string name = first->name;
  Child c({"--shm", name, "0.2", "12"});
  ASSERT_TRUE(c.wait_for_stdout("     400 ", 10'000));
  first.reset();  // the writer stops and unlinks the segment: the mapping reads "stopped"
  ASSERT_TRUE(c.wait_for_stdout("STOPPED", 10'000));
  shm::SegmentWriter second = shm::SegmentWriter::create(name, shm::WriterInfo{kHour, 0});
  second.set_running();
  for (uint64_t seq = 1; seq <= 7; ++seq) publish_sample(second, seq, shm::monotonic_ns());
  const Output o = c.finish();
  EXPECT_EQ(o.exit_status, 1) << o.out;
  const std::size_t last = o.out.rfind('\n', o.out.size() - 2);
  EXPECT_TRUE(contains(o.out.substr(last), "       7 ")) << "the new writer's sample 7: " << o.out;
  EXPECT_TRUE(contains(o.out.substr(last), " ok ")) << o.out;
}

// A healthy run end to end stays 0 (the worst-of rule does not invent failures).
TEST(CubestatExit, IntervalModeHealthyRunIsZero) {
  const FixedSegment seg("healthy_run");
  const Output o = run({"--shm", seg.name, "0.1", "3"});
  EXPECT_EQ(o.exit_status, 0) << o.out;
}

}  // namespace
}  // namespace cubed::cubestat::test
