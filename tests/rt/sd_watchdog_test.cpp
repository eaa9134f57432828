// rt::SdWatchdog against a fake systemd: an AF_UNIX datagram socket in a temporary directory
// as NOTIFY_SOCKET, WATCHDOG_USEC in the environment (what systemd passes with WatchdogSec=).
// READY=1 once the counter moves, WATCHDOG=1 while it advances, none once it stops (at most
// one pet already earned before the stop), STOPPING=1 at the end. Counts are loose: the
// thread may be starved on a loaded 2-core machine, but it never pets without progress.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "rt/sd_watchdog.hpp"

namespace cubed::rt {
namespace {

class FakeSystemd {
 public:
  FakeSystemd() : path_("/tmp/cubed_sd_watchdog." + std::to_string(::getpid()) + ".sock") {
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path_.c_str());
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    timeval tv{0, 20'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    ::setenv("WATCHDOG_USEC", "200000", 1);  // WatchdogSec=0.2s: a pet every 100 ms
    ::unsetenv("WATCHDOG_PID");
  }
  ~FakeSystemd() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  bool bound() const { return bound_; }
  // Every message received for `for_ms`.
  std::vector<std::string> collect(int for_ms) {
    std::vector<std::string> got;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(for_ms);
    char buf[256];
    while (std::chrono::steady_clock::now() < until) {
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n > 0) got.emplace_back(buf, static_cast<size_t>(n));
    }
    return got;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

int count(const std::vector<std::string>& msgs, const std::string& what) {
  int n = 0;
  for (const auto& m : msgs) n += m.find(what) != std::string::npos ? 1 : 0;
  return n;
}

TEST(SdWatchdog, PetsOnlyWhileTheCounterAdvances) {
  FakeSystemd systemd;
  ASSERT_TRUE(systemd.bound());
  std::atomic<uint64_t> counter{0};
  std::atomic<bool> advance{true};
  std::jthread loop([&](std::stop_token stop) {
    while (!stop.stop_requested()) {
      if (advance.load()) counter.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  {
    SdWatchdog watchdog([&] { return counter.load(std::memory_order_relaxed); }, 5'000'000, "test loop");
    const std::vector<std::string> running = systemd.collect(1500);
    ASSERT_FALSE(running.empty()) << "nothing arrived on NOTIFY_SOCKET";
    EXPECT_EQ(running.front(), "READY=1\nSTATUS=test loop") << "READY=1 first, with the status";
    EXPECT_TRUE(watchdog.ready_sent());
    const int pets = count(running, "WATCHDOG=1");
    EXPECT_GE(pets, 3) << "about 15 expected in 1.5 s at a 100 ms interval";

    advance.store(false);
    const std::vector<std::string> hung = systemd.collect(1500);
    const int late = count(hung, "WATCHDOG=1");
    EXPECT_LE(late, 1) << "a stopped counter earns at most the one pet earned before it stopped";
    std::printf("WATCHDOG=1: %d in 1.5 s advancing, %d in 1.5 s stopped\n", pets, late);

    advance.store(true);
    EXPECT_GE(count(systemd.collect(1000), "WATCHDOG=1"), 2) << "pets resume with the counter";
  }
  const std::vector<std::string> end = systemd.collect(100);
  EXPECT_EQ(count(end, "STOPPING=1"), 1) << "the destructor says it stops";
}

TEST(SdWatchdog, NoReadyBeforeTheFirstCycle) {
  FakeSystemd systemd;
  ASSERT_TRUE(systemd.bound());
  SdWatchdog watchdog([] { return uint64_t{0}; }, 5'000'000, "never");
  const std::vector<std::string> msgs = systemd.collect(600);
  EXPECT_EQ(count(msgs, "READY=1"), 0);
  EXPECT_EQ(count(msgs, "WATCHDOG=1"), 0) << "a loop that never ran is never petted";
  EXPECT_FALSE(watchdog.ready_sent());
}

}  // namespace
}  // namespace cubed::rt
