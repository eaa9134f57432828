#include "stall_probe.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <functional>
#include <cstdio>
#include <utility>

namespace cubed::latency {
namespace {

constexpr int64_t kTickNs = StallProbe::kTickNs;
constexpr std::size_t kCapacity = 8192;  // stalls kept per CPU; later ones are counted, not kept

int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

// One CPU's record: written by its own thread only; the count is published with release so a
// reader that acquires it sees the entries below it complete.
struct StallProbe::Cpu {
  int cpu = 0;
  std::atomic<bool> realtime{false};
  std::atomic<bool> started{false};
  std::atomic<std::size_t> count{0};
  std::array<Stall, kCapacity> stalls{};
  // Allocated and touched before the thread starts, so a tick never takes a page fault.
  std::vector<int64_t> lateness = std::vector<int64_t>(kLatenessCapacity, 0);
  std::atomic<std::size_t> ticks{0};
};

StallProbe::StallProbe(int priority, int64_t threshold_ns) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &allowed)) continue;
    cpus_.push_back(std::make_unique<Cpu>());
    cpus_.back()->cpu = c;
  }
  for (auto& cpu : cpus_)
    threads_.emplace_back(run, std::ref(*cpu), priority, threshold_ns, std::cref(stop_));
  // Wait until each thread has taken its CPU and priority, so the window a caller measures is covered.
  for (auto& cpu : cpus_)
    while (!cpu->started.load(std::memory_order_acquire)) std::this_thread::yield();
}

StallProbe::~StallProbe() {
  stop_.store(true, std::memory_order_relaxed);
  for (std::thread& t : threads_) t.join();
}

void StallProbe::run(Cpu& cpu, int priority, int64_t threshold_ns, const std::atomic<bool>& stop) {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu.cpu, &one);
  const sched_param param{priority};
  const bool pinned = pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
  const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  cpu.realtime.store(pinned && fifo, std::memory_order_relaxed);
  cpu.started.store(true, std::memory_order_release);
  int64_t due = now_ns() + kTickNs;
  while (!stop.load(std::memory_order_relaxed)) {
    const timespec ts{static_cast<time_t>(due / 1'000'000'000), static_cast<long>(due % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    const int64_t woke = now_ns();
    const int64_t late = woke - due;
    const std::size_t tick = cpu.ticks.load(std::memory_order_relaxed);
    if (tick < kLatenessCapacity) {
      cpu.lateness[tick] = late;
      cpu.ticks.store(tick + 1, std::memory_order_release);
    }
    if (late > threshold_ns) {
      const std::size_t n = cpu.count.load(std::memory_order_relaxed);
      if (n < kCapacity) {
        cpu.stalls[n] = Stall{cpu.cpu, due, late};
        cpu.count.store(n + 1, std::memory_order_release);
      }
    }
    due = std::max(due + kTickNs, woke + kTickNs / 2);  // no catch-up burst after a stall
  }
}

bool StallProbe::realtime() const noexcept {
  if (cpus_.empty()) return false;
  return std::all_of(cpus_.begin(), cpus_.end(),
                     [](const auto& c) { return c->realtime.load(std::memory_order_relaxed); });
}

std::vector<Stall> StallProbe::stalls_ending_between(int64_t from_ns, int64_t to_ns) const {
  std::vector<Stall> found;
  for (const auto& cpu : cpus_) {
    const std::size_t n = cpu->count.load(std::memory_order_acquire);
    for (std::size_t i = 0; i < n; ++i) {
      const Stall& s = cpu->stalls[i];
      if (s.end_ns() >= from_ns && s.end_ns() <= to_ns) found.push_back(s);
    }
  }
  std::sort(found.begin(), found.end(), [](const Stall& a, const Stall& b) { return a.start_ns < b.start_ns; });
  return found;
}

int64_t StallProbe::longest_ending_between(int64_t from_ns, int64_t to_ns) const {
  int64_t longest = 0;
  for (const Stall& s : stalls_ending_between(from_ns, to_ns)) longest = std::max(longest, s.length_ns);
  return longest;
}

ExactSummary StallProbe::lateness() const {
  std::vector<int64_t> all;
  for (const auto& cpu : cpus_) {
    const std::size_t n = cpu->ticks.load(std::memory_order_acquire);
    all.insert(all.end(), cpu->lateness.begin(), cpu->lateness.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return summarize(std::move(all));
}

std::string StallProbe::describe(int64_t from_ns, int64_t to_ns, int64_t origin_ns) const {
  std::string out;
  for (const Stall& s : stalls_ending_between(from_ns, to_ns)) {
    char line[96];
    std::snprintf(line, sizeof line, "%scpu %d: %.1f ms at t+%.3f s", out.empty() ? "" : ", ", s.cpu,
                  static_cast<double>(s.length_ns) * 1e-6, static_cast<double>(s.start_ns - origin_ns) * 1e-9);
    out += line;
  }
  return out.empty() ? "none" : out;
}

}  // namespace cubed::latency
