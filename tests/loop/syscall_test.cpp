// The loop's thread makes, per cycle, only the edge wait (ppoll + read of the timerfd) and the
// burst's ioctl (none on the in-process fake bus); clock reads go through the vDSO and are not
// syscalls. The real `cubed` runs on config/sim.toml under `strace -f -ff` twice, for a short
// and a long run: whatever the loop's thread calls more often in the long run is per-cycle
// work, and only ppoll / read / ioctl may be, at most ~3 calls a cycle. Start-up and shutdown
// are the same in both runs and cancel out.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "strace_counts.hpp"

namespace cubed::test {
namespace {

constexpr uint64_t kShortCycles = 200;   // 1 s at 5 ms
constexpr uint64_t kLongCycles = 1000;   // 5 s
// A syscall whose count differs by at most this between the runs is start-up noise (e.g. the
// log drain's first lines), not per-cycle work: 2 % of the extra cycles.
constexpr uint64_t kNoise = (kLongCycles - kShortCycles) / 50;

std::string source_dir() {
  const char* dir = std::getenv("CUBED_SOURCE_DIR");
  return dir != nullptr ? dir : CUBED_SOURCE_DIR_FALLBACK;
}

std::string work_dir() {
  const char* dir = std::getenv("CUBED_BINARY_DIR");
  return std::string(dir != nullptr ? dir : "/tmp") + "/loop_syscall_test";
}

int run_shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The loop's thread of one traced run: the thread with the most syscalls.
ThreadTrace traced_loop_thread(uint64_t cycles) {
  const std::string dir = work_dir() + "/cycles_" + std::to_string(cycles);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string shm = "/cubed.strace." + std::to_string(getpid()) + "." + std::to_string(cycles);
  const std::string command = "strace -f -ff -o " + dir + "/trace " + CUBED_EXE + " --config " + source_dir() +
                              "/config/sim.toml --allow-non-rt --shm " + shm + " --cycles " +
                              std::to_string(cycles) + " >" + dir + "/cubed.log 2>&1";
  const int status = run_shell(command);
  EXPECT_EQ(status, 0) << command << " (see " << dir << "/cubed.log)";
  const auto traces = read_thread_traces(dir, "trace");
  ThreadTrace loop;
  for (const auto& [tid, t] : traces)
    if (t.total() > loop.total()) loop = t;
  std::printf("%llu cycles: %zu threads traced in %s; loop thread %ld made %llu syscalls\n",
              static_cast<unsigned long long>(cycles), traces.size(), dir.c_str(), loop.tid,
              static_cast<unsigned long long>(loop.total()));
  return loop;
}

TEST(LoopSyscalls, OnlyTheEdgeWaitAndTheBurstGrowWithTheCycles) {
  if (run_shell("command -v strace >/dev/null 2>&1") != 0) GTEST_SKIP() << "strace is not installed";
  if (const char* emulator = std::getenv("CUBED_TEST_EMULATOR"); emulator != nullptr && *emulator != '\0') {
    GTEST_SKIP() << "under " << emulator << ": strace sees the translator's own system calls (its locks, its "
                 << "signal handling) beside cubed's, so the count measures qemu, not the loop";
  }
  if (run_shell("strace -f -o /dev/null true >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "strace cannot trace here (ptrace not permitted: container seccomp or yama ptrace_scope)";

  const ThreadTrace short_run = traced_loop_thread(kShortCycles);
  const ThreadTrace long_run = traced_loop_thread(kLongCycles);
  ASSERT_GT(long_run.total(), 0u);

  const std::set<std::string> allowed = {"ppoll", "read", "ioctl"};
  const uint64_t extra_cycles = kLongCycles - kShortCycles;
  uint64_t extra_calls = 0;
  std::set<std::string> names;
  for (const auto& [name, n] : long_run.counts) names.insert(name);
  for (const auto& [name, n] : short_run.counts) names.insert(name);
  for (const std::string& name : names) {
    const auto count = [&](const ThreadTrace& t) {
      const auto it = t.counts.find(name);
      return it == t.counts.end() ? uint64_t{0} : it->second;
    };
    const uint64_t a = count(short_run), b = count(long_run);
    const uint64_t grew = b > a ? b - a : 0;
    extra_calls += grew;
    std::printf("  %-20s %6llu -> %6llu  (%.3f per cycle)\n", name.c_str(), static_cast<unsigned long long>(a),
                static_cast<unsigned long long>(b), static_cast<double>(grew) / static_cast<double>(extra_cycles));
    if (grew > kNoise) {
      EXPECT_TRUE(allowed.count(name) == 1) << name << " grows with the cycles: " << a << " -> " << b;
    }
  }
  const double per_cycle = static_cast<double>(extra_calls) / static_cast<double>(extra_cycles);
  std::printf("loop thread: %.3f syscalls per cycle\n", per_cycle);
  EXPECT_LE(per_cycle, 3.0);
  // The wait is seen once a cycle; otherwise the wrong thread (or nothing) was measured.
  const auto ppoll_short = short_run.counts.count("ppoll") ? short_run.counts.at("ppoll") : 0;
  const auto ppoll_long = long_run.counts.count("ppoll") ? long_run.counts.at("ppoll") : 0;
  EXPECT_GE(ppoll_long - ppoll_short, extra_cycles * 9 / 10);
}

}  // namespace
}  // namespace cubed::test
