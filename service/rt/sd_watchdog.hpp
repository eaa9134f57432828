// The systemd supervisory thread of a real-time process (not real-time itself; cubed's loop and
// cube-balancer's share it): tells systemd READY=1 once the watched counter first moves, and
// sends WATCHDOG=1 at half of WatchdogSec= only while the counter keeps advancing, so a hung
// loop, not only a dead process, gets killed by systemd (systemd.service(5) WatchdogSec=,
// sd_notify(3)). Without NOTIFY_SOCKET / WATCHDOG_USEC in the environment it sends nothing.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <stop_token>
#include <string>
#include <thread>

namespace cubed::rt {

class SdWatchdog {
 public:
  // progress(): the loop's counter (read from this thread: an atomic). period_ns: the loop's,
  // bounds the check interval (10 periods at most). ready_status: STATUS= sent with READY=1.
  // pet = false: never WATCHDOG=1, whatever systemd asks (READY=1 and STOPPING=1 as always).
  SdWatchdog(std::function<uint64_t()> progress, int64_t period_ns, std::string ready_status, bool pet = true);
  ~SdWatchdog();  // stops and joins at once (it does not wait out its tick); sends STOPPING=1
  SdWatchdog(const SdWatchdog&) = delete;
  SdWatchdog& operator=(const SdWatchdog&) = delete;

  bool ready_sent() const noexcept { return ready_.load(std::memory_order_relaxed); }
  // systemd's WatchdogSec= for this process (WATCHDOG_USEC, WATCHDOG_PID), µs; 0 = none.
  static uint64_t requested_usec() noexcept;

 private:
  void run(std::stop_token stop);

  std::function<uint64_t()> progress_;
  int64_t period_ns_;
  std::string ready_message_;
  bool pet_;
  std::atomic<bool> ready_{false};
  std::jthread thread_;  // last: started after every member it uses exists
};

}  // namespace cubed::rt
