#include "wake_path.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>
#include <vector>

namespace cubed::latency {
namespace {

constexpr int64_t kNsPerSecond = 1'000'000'000;

int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

timespec to_timespec(int64_t ns) noexcept {
  return timespec{static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
}

std::string take_cpu_and_priority(int cpu, int priority) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set); e != 0)
    return "cannot pin to CPU " + std::to_string(cpu) + ": " + std::strerror(e);
  sched_param sp{};
  sp.sched_priority = priority;
  if (int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); e != 0)
    return "SCHED_FIFO " + std::to_string(priority) + " refused: " + std::strerror(e);
  return {};
}

void run_on_thread(const WakePathOptions& o, WakePathResult& r) {
  const auto cycles = static_cast<std::size_t>(static_cast<int64_t>(o.duration_s) * kNsPerSecond / o.period_ns);
  // Allocated and touched before the first wait: no page fault inside the measurement.
  std::vector<int64_t> woken(cycles, 0), after_read(cycles, 0);
  if (std::string e = take_cpu_and_priority(o.cpu, o.priority); !e.empty()) {
    r.error = e;
    return;
  }
  r.realtime = true;
  int fd = -1;
  // The first wake-up one period after the next whole period, as the fake data-ready's grid.
  int64_t next = (now_ns() / o.period_ns + 2) * o.period_ns + o.phase_ns;
  if (o.path == WakePath::timerfd) {
    fd = timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
    itimerspec spec{};
    spec.it_value = to_timespec(next);
    spec.it_interval = to_timespec(o.period_ns);
    if (fd < 0 || timerfd_settime(fd, TFD_TIMER_ABSTIME, &spec, nullptr) != 0) {
      r.error = std::string("timerfd: ") + std::strerror(errno);
      if (fd >= 0) close(fd);
      return;
    }
  }
  std::size_t n = 0;
  uint64_t expiries = 0;
  while (n < cycles) {
    if (o.path == WakePath::nanosleep) {
      const timespec ts = to_timespec(next);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      woken[n] = now_ns() - next;
      after_read[n] = woken[n];
      next += o.period_ns;
      ++n;
      continue;
    }
    pollfd pfd{fd, POLLIN, 0};
    const timespec timeout = to_timespec(2 * o.period_ns);
    const int p = ppoll(&pfd, 1, &timeout, nullptr);
    const int64_t t_woken = now_ns();
    if (p <= 0) continue;
    uint64_t count = 0;
    if (read(fd, &count, sizeof count) != static_cast<ssize_t>(sizeof count)) continue;
    const int64_t t_read = now_ns();
    expiries += count;
    // The newest expiry is the one this wake-up answers (as the data-ready reports the newest edge).
    const int64_t due = next + static_cast<int64_t>(expiries - 1) * o.period_ns;
    woken[n] = t_woken - due;
    after_read[n] = t_read - due;
    ++n;
  }
  if (fd >= 0) close(fd);
  r.woken = summarize(woken);
  r.after_read = summarize(after_read);
}

}  // namespace

const char* to_string(WakePath path) noexcept { return path == WakePath::timerfd ? "timerfd" : "nanosleep"; }

WakePathResult run_wake_path(const WakePathOptions& options) {
  WakePathResult r;
  if (options.period_ns <= 0 || options.duration_s <= 0 || options.phase_ns < 0 ||
      options.phase_ns >= options.period_ns) {
    r.error = "period and duration must be positive, the phase within [0, period)";
    return r;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    r.error = std::string("mlockall: ") + std::strerror(errno);
    return r;
  }
  std::thread t(run_on_thread, std::cref(options), std::ref(r));
  t.join();
  return r;
}

}  // namespace cubed::latency
