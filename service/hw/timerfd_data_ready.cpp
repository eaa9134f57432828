#include "hw/timerfd_data_ready.hpp"

#include <poll.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include <cubed/shm/clock.hpp>

namespace cubed::hw {
namespace {

constexpr int64_t kNsPerS = 1'000'000'000;

timespec to_timespec(int64_t ns) noexcept {
  return timespec{static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)};
}

// errno first: nothing after the failed call may overwrite it.
Edge wait_error(int err, uint32_t skipped) noexcept {
  return Edge{Edge::Kind::error, shm::monotonic_ns(), skipped, err};
}

}  // namespace

TimerfdDataReady::TimerfdDataReady(int64_t period_ns, TimerfdDataReadyOptions options)
    : period_ns_(period_ns), options_(std::move(options)), rng_(options_.drop_seed) {
  if (period_ns_ <= 0) {
    throw std::invalid_argument(fmt::format("timerfd data-ready: period must be > 0 ns, got {}", period_ns_));
  }
  if (!(options_.drop_fraction >= 0.0 && options_.drop_fraction <= 1.0)) {
    throw std::invalid_argument(
        fmt::format("timerfd data-ready: drop fraction must be in [0, 1], got {}", options_.drop_fraction));
  }
  if (options_.delay_every_nth != 0 && !(options_.delay_ns > 0 && options_.delay_ns < period_ns_)) {
    throw std::invalid_argument(fmt::format("timerfd data-ready: an edge's delay must be in (0, {}) ns, got {}",
                                            period_ns_, options_.delay_ns));
  }
  drop_threshold_ = options_.drop_fraction >= 1.0
                        ? UINT64_MAX
                        : static_cast<uint64_t>(std::ldexp(options_.drop_fraction, 64));
  fmt::format_to_n(name_, sizeof(name_) - 1, "timerfd {} us", period_ns_ / 1000);
  fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC | TFD_NONBLOCK);
  if (fd_ < 0) {
    throw std::runtime_error(fmt::format("timerfd_create(CLOCK_MONOTONIC): {}", std::strerror(errno)));
  }
  // First expiry at the next grid point: edges at k·period + phase exactly.
  first_edge_ns_ = grid_point_at_or_before(shm::monotonic_ns(), period_ns_) + period_ns_;
  itimerspec spec{};
  spec.it_value = to_timespec(first_edge_ns_);
  spec.it_interval = to_timespec(period_ns_);
  if (::timerfd_settime(fd_, TFD_TIMER_ABSTIME, &spec, nullptr) < 0) {
    const int err = errno;
    ::close(fd_);
    throw std::runtime_error(fmt::format("timerfd_settime: {}", std::strerror(err)));
  }
}

TimerfdDataReady::~TimerfdDataReady() {
  if (fd_ >= 0) ::close(fd_);
}

bool TimerfdDataReady::drop(uint64_t k) noexcept {
  bool lost = options_.drop_every_nth != 0 && k % options_.drop_every_nth == 0;
  if (drop_threshold_ != 0) {
    // splitmix64 (Steele, Lea, Flood 2014): one draw per edge, so the pattern depends only on
    // the seed and the edge number, never on the timing of the waits.
    uint64_t z = (rng_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    lost = lost || z < drop_threshold_;
  }
  if (lost) ++dropped_;
  return lost;
}

bool TimerfdDataReady::rises(uint64_t k) noexcept {
  const int64_t t = edge_time_ns(k);
  // The host's read falls the level only if it came after the level rose and before this
  // conversion (a read after it finds the level high at this conversion: no edge now).
  const int64_t read_ns = options_.data_read_ns();
  if (level_high_ && read_ns >= high_since_ns_ && read_ns < t) level_high_ = false;
  if (level_high_) {
    ++no_edge_conversions_;
    return false;
  }
  level_high_ = true;
  high_since_ns_ = t;
  return true;
}

Edge TimerfdDataReady::wait(int64_t timeout_ns) noexcept {
  const int64_t deadline = shm::monotonic_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  const bool level = static_cast<bool>(options_.data_read_ns);
  uint32_t skipped = 0;
  for (bool first = true;; first = false) {
    const int64_t now = shm::monotonic_ns();
    if (delay_pending_ && now >= pending_due_ns_) {  // the delayed interrupt arrives
      delay_pending_ = false;
      return Edge{Edge::Kind::edge, edge_time_ns(pending_edge_), skipped, 0};
    }
    if (now >= deadline && !first) break;  // a spent timeout still looks once
    const int64_t until = delay_pending_ && pending_due_ns_ < deadline ? pending_due_ns_ : deadline;
    const int64_t left = until > now ? until - now : 0;
    pollfd pfd{fd_, POLLIN, 0};
    const timespec ts = to_timespec(left);
    const int r = ::ppoll(&pfd, 1, &ts, wait_mask());
    if (r < 0) return wait_error(errno, skipped);  // EINTR too: a stop signal ends the wait now
    if (r == 0) continue;
    uint64_t count = 0;
    if (::read(fd_, &count, sizeof(count)) != static_cast<ssize_t>(sizeof(count))) {
      if (errno == EAGAIN) continue;
      return wait_error(errno, skipped);
    }
    const uint64_t first_new = expirations_ + 1;
    expirations_ += count;
    // In order: each expiry is a conversion; it raises an edge (level model: only from a low
    // level), whose interrupt fault injection may lose. The newest edge that got through wins.
    uint64_t newest = 0;
    uint32_t edges = 0;
    for (uint64_t k = first_new; k <= expirations_; ++k) {
      if (level && !rises(k)) continue;
      if (drop(k)) continue;
      if (options_.delay_every_nth != 0 && k % options_.delay_every_nth == 0) {
        ++delayed_;
        delay_pending_ = true;  // a delay shorter than a period: at most one outstanding
        pending_edge_ = k;
        pending_due_ns_ = edge_time_ns(k) + options_.delay_ns;
        continue;
      }
      newest = k;
      ++edges;
    }
    if (edges == 0) continue;  // no edge reached the line (yet): keep waiting
    if (delay_pending_ && pending_edge_ < newest) {
      delay_pending_ = false;  // it arrived before this newer one: an older edge, skipped
      ++edges;
    }
    skipped += edges - 1;
    return Edge{Edge::Kind::edge, edge_time_ns(newest), skipped, 0};
  }
  return Edge{Edge::Kind::timeout, shm::monotonic_ns(), skipped, 0};
}

}  // namespace cubed::hw
