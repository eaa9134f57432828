#pragma once
// ChannelFollower<T>: the reading end of a Channel<T> (channel.hpp) for a real-time thread that
// must never open anything itself. That thread calls read() every cycle: a seqlock read, no
// syscall, no allocation. Opening the name (shm_open, mmap, allocation), and opening it again when
// the writer stopped or restarted (a restarted writer is a new segment, a new generation), happens
// on a helper thread at SCHED_OTHER.
//
// The one ChannelReader is handed between the two threads without a lock: `owner_` says who may
// touch `reader_`; each hand-over is a release store that the other side's acquire load pairs
// with, so every access by one owner happens-before every access by the next (also on ARM).
//
// Users: the simulated motor driver (cube-balancer's commands) and the service loop (the motor
// driver's report, the estimator's drive input).
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>
#include <utility>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/names.hpp>
#include <cubed/shm/segment_error.hpp>

namespace cubed::shm {

enum class FollowResult : uint8_t {
  ok,       // `out` holds the newest message
  absent,   // no channel under the name (yet), or the helper is (re)opening it now
  stopped,  // the writer marked it stopped (an orderly exit); the helper looks for a new one
  busy,     // the writer stayed mid-write on every attempt (or died in a write)
};

template <class T>
class ChannelFollower {
 public:
  // How often the helper looks for work, and so how soon an absent channel is found.
  static constexpr int64_t kDefaultPollNs = 20'000'000;
  // A live writer's store takes ~100 ns; a dead one's never ends. 20 us of retries, then busy:
  // the loop's cycle must not wait on a preempted or dead writer.
  static constexpr int64_t kReadBudgetNs = 20'000;
  // This many busy reads in a row: the writer died in a write (kill -9). Its segment stays
  // mid-write for ever, and a restarted writer replaces it under the same name, so the helper
  // looks for that one (20 reads: 100 ms at the loop's 200 Hz).
  static constexpr unsigned kBusyReadsBeforeReopen = 20;
  // A writer sizes and fills its new channel within microseconds; one still unfinished after
  // this long died creating it, and that is worth a log line.
  static constexpr std::chrono::seconds kUnfinishedGrace{1};

  // Starts the helper, which tries to open `name` at once. on_event, if set, is called on the
  // helper thread with one line when the channel is found or lost (for the service's log), and
  // when what has the name is refused (a squatter: not a regular file, another user's).
  // `writer_user`: whom, besides root and itself, it trusts as the writer (ChannelReader::open).
  explicit ChannelFollower(std::string name, std::function<void(const std::string&)> on_event = {},
                           int64_t poll_ns = kDefaultPollNs, std::string writer_user = channel_writer_user<T>())
      : name_(std::move(name)), writer_user_(std::move(writer_user)), on_event_(std::move(on_event)),
        poll_ns_(poll_ns) {
    if (!valid_name(name_))  // at start-up, not silently absent for ever
      throw SegmentError(name_, "invalid name (" + std::to_string(name_.size()) + " characters): expected " + name_rule());
    helper_ = std::jthread([this](std::stop_token stop) { helper(std::move(stop)); });
  }
  ~ChannelFollower() {
    helper_.request_stop();
    if (helper_.joinable()) helper_.join();
  }
  ChannelFollower(const ChannelFollower&) = delete;
  ChannelFollower& operator=(const ChannelFollower&) = delete;

  // The real-time side (one thread only). No syscall, no allocation. An absent or stopped
  // channel is handed to the helper at once, one stuck mid-write after kBusyReadsBeforeReopen.
  [[nodiscard]] FollowResult read(T& out) noexcept {
    if (owner_.load(std::memory_order_acquire) != kLoopOwns) return FollowResult::absent;
    if (!reader_) {
      owner_.store(kHelperOwns, std::memory_order_release);
      return FollowResult::absent;
    }
    if (reader_->writer_state() == WriterState::stopped) {
      owner_.store(kHelperOwns, std::memory_order_release);
      return FollowResult::stopped;
    }
    if (reader_->read(out, kReadBudgetNs) == ReadResult::ok) {
      busy_run_ = 0;
      return FollowResult::ok;
    }
    if (++busy_run_ >= kBusyReadsBeforeReopen) {
      busy_run_ = 0;
      owner_.store(kHelperOwns, std::memory_order_release);
    }
    return FollowResult::busy;
  }

  // The real-time side: the channel went quiet (its messages stale, or busy) for longer than the
  // caller tolerates; let the helper look for a restarted writer. No-op while the helper has it.
  void reopen() noexcept {
    if (owner_.load(std::memory_order_relaxed) == kLoopOwns) owner_.store(kHelperOwns, std::memory_order_release);
  }

  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  enum Owner : uint32_t { kLoopOwns = 0, kHelperOwns = 1 };

  void helper(std::stop_token stop) noexcept {
    // Started from the service's set-up, possibly at SCHED_FIFO, which a thread inherits: this
    // one does slow work only and must not compete with the loop. Named for `ps -L`.
    const sched_param normal{0};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    pthread_setname_np(pthread_self(), "shm-follower");
    std::mutex m;
    std::condition_variable_any wake;
    bool connected = false;
    std::string refused;  // the last refusal told, so a squatter is logged once, not every poll
    std::chrono::steady_clock::time_point unfinished_since{};  // of the current unfinished run
    bool unfinished = false;
    while (!stop.stop_requested()) {
      if (owner_.load(std::memory_order_acquire) == kHelperOwns) {
        try {
          if (!reader_ || reader_->writer_state() == WriterState::stopped || reader_->generation_changed()) {
            reader_.reset();
            reader_.emplace(ChannelReader<T>::open(name_, writer_user_));
            connected = true;
            refused.clear();
            event("following " + name_ + " (writer pid " + std::to_string(reader_->header().writer_pid) + ")");
          }
        } catch (const std::exception& e) {
          // Absent or not (yet) valid: the real-time side reads "absent"; try again next poll.
          // Anything but plain absence is told once (a squatter, a header out of range); a
          // channel caught while its writer creates it only when it stays unfinished.
          reader_.reset();
          if (connected) event(name_ + " gone");
          connected = false;
          const auto* segment_error = dynamic_cast<const SegmentError*>(&e);
          const auto cause = segment_error ? segment_error->cause() : SegmentError::Cause::invalid;
          const auto now = std::chrono::steady_clock::now();
          if (cause == SegmentError::Cause::unfinished && !unfinished) unfinished_since = now;
          unfinished = cause == SegmentError::Cause::unfinished;
          const bool tell = cause == SegmentError::Cause::invalid ||
                            (unfinished && now - unfinished_since >= kUnfinishedGrace);
          const std::string why = e.what();
          if (tell && why != refused) event("refused: " + why);
          // A squatter that comes back after the name was free is told again.
          if (tell || cause == SegmentError::Cause::absent) refused = why;
        }
        owner_.store(kLoopOwns, std::memory_order_release);
      }
      std::unique_lock lock(m);
      wake.wait_for(lock, stop, std::chrono::nanoseconds(poll_ns_), [] { return false; });
    }
  }

  void event(const std::string& line) noexcept {
    try {
      if (on_event_) on_event_(line);
    } catch (...) {
      // A failing log must not end the helper.
    }
  }

  std::string name_;
  std::string writer_user_;
  std::function<void(const std::string&)> on_event_;
  int64_t poll_ns_;
  // Owned by whoever owner_ names (see the top of the file).
  std::optional<ChannelReader<T>> reader_;
  std::atomic<uint32_t> owner_{kHelperOwns};
  unsigned busy_run_ = 0;  // real-time side only
  std::jthread helper_;  // last: started after every member it uses exists
};

}  // namespace cubed::shm
