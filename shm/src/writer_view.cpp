#include <cubed/shm/writer_view.hpp>

#include <sys/types.h>

#include <cstdint>

#include <cubed/shm/writer_process.hpp>

namespace cubed::shm {

const char* to_string(WriterView v) noexcept {
  switch (v) {
    case WriterView::none: return "none";
    case WriterView::live: return "live";
    case WriterView::late: return "late";
    case WriterView::gone: return "gone";
    case WriterView::stopped: return "stopped";
  }
  return "unknown";
}

WriterView WriterWatch::view(const WriterStamp& w, std::optional<int64_t> newest_ns, int64_t now_ns) noexcept {
  const bool another = !seen_ || w.generation != judged_.generation || w.pid != judged_.pid ||
                       w.created_ns != judged_.created_ns;
  if (another) {
    judged_ = w;
    seen_ = true;
    gone_ = false;
  }
  if (w.state == WriterState::stopped) return WriterView::stopped;
  // Either way round: a stamp further ahead of this clock than the bound would never age.
  // The stamps are another process's: a difference that overflows is no fresh message either.
  const int64_t late_ns = late_after_ns(w.period_ns);
  int64_t age_ns = 0, ahead_ns = 0;
  const bool fresh = newest_ns && !__builtin_sub_overflow(now_ns, *newest_ns, &age_ns) &&
                     !__builtin_sub_overflow(*newest_ns, now_ns, &ahead_ns) && age_ns <= late_ns && ahead_ns <= late_ns;
  // Its process: at first sight (a monitor started after the kill must not show it live for the
  // first 10 periods), as soon as it is no longer live, then every kWriterCheckEveryNs.
  if (!gone_ && (another || (!fresh && now_ns >= next_check_ns_))) {
    next_check_ns_ = now_ns + kWriterCheckEveryNs;
    gone_ = !alive_since(static_cast<pid_t>(w.pid), w.created_ns);
  }
  if (fresh) next_check_ns_ = INT64_MIN;
  if (gone_) return WriterView::gone;
  if (!newest_ns) return WriterView::none;
  return fresh ? WriterView::live : WriterView::late;
}

}  // namespace cubed::shm
