#include "rt/sd_watchdog.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <utility>

#include <systemd/sd-daemon.h>

#include "rt/helper_thread.hpp"

namespace cubed::rt {

SdWatchdog::SdWatchdog(std::function<uint64_t()> progress, int64_t period_ns, std::string ready_status, bool pet)
    : progress_(std::move(progress)),
      period_ns_(period_ns),
      ready_message_("READY=1\nSTATUS=" + ready_status),
      pet_(pet),
      thread_([this](std::stop_token stop) { run(std::move(stop)); }) {}

SdWatchdog::~SdWatchdog() {
  thread_.request_stop();  // wakes its wait at once
  if (thread_.joinable()) thread_.join();
  sd_notify(0, "STOPPING=1");
}

uint64_t SdWatchdog::requested_usec() noexcept {
  // sd_watchdog_enabled: > 0 when systemd set WatchdogSec= for us (WATCHDOG_USEC in the env).
  uint64_t usec = 0;
  return sd_watchdog_enabled(0, &usec) > 0 ? usec : 0;
}

void SdWatchdog::run(std::stop_token stop) {
  become_helper_thread("watchdog");
  const uint64_t watchdog_usec = pet_ ? requested_usec() : 0;
  const bool watchdog = watchdog_usec > 0;
  // Check at least 20 times per period of the watchdog, and never slower than 10 loop periods.
  auto tick = std::chrono::nanoseconds(period_ns_ * 10);
  if (watchdog) tick = std::min(tick, std::chrono::nanoseconds(watchdog_usec * 1000 / 20));
  const auto pet_interval = std::chrono::microseconds(watchdog_usec / 2);

  uint64_t last_seen = 0;
  auto last_pet = std::chrono::steady_clock::now();
  bool advanced_since_pet = false;
  std::mutex m;
  std::condition_variable_any wake;
  for (;;) {
    {
      std::unique_lock lock(m);  // a tick, or less when the stop is requested
      wake.wait_for(lock, stop, tick, [] { return false; });
    }
    if (stop.stop_requested()) break;
    const uint64_t now_seen = progress_();
    if (now_seen != last_seen) advanced_since_pet = true;
    last_seen = now_seen;
    if (now_seen > 0 && !ready_.load(std::memory_order_relaxed)) {
      sd_notify(0, ready_message_.c_str());
      ready_.store(true, std::memory_order_relaxed);
    }
    const auto now = std::chrono::steady_clock::now();
    if (watchdog && now - last_pet >= pet_interval) {
      // Only a loop that advanced since the last pet earns the next one.
      if (advanced_since_pet) sd_notify(0, "WATCHDOG=1");
      advanced_since_pet = false;
      last_pet = now;
    }
  }
}

}  // namespace cubed::rt
