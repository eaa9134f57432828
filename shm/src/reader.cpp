#include <cubed/shm/reader.hpp>

#include <time.h>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/segment_error.hpp>

#include "shm_object.hpp"
#include "validation.hpp"

namespace cubed::shm {
namespace {

// Opens, checks and maps `name` read-only, then validates the header; the checks run on a
// read-only mapping, so a garbage segment can be refused but never damaged.
Mapping map_validated(const std::string& name, const std::string& writer_user) {
  detail::check_segment_name(name);
  const std::optional<detail::OpenedObject> object = detail::open_trusted(name, writer_user);
  if (!object) throw SegmentError(name, "does not exist (is cubed running? `systemctl status cubed`)",
                       SegmentError::Cause::absent);
  if (object->size < sizeof(Header))  // 0: created, not yet sized (shm_object.cpp)
    throw SegmentError(name,
                       "size is " + std::to_string(object->size) + " bytes, expected " +
                           std::to_string(sizeof(Segment)) + " (not a cubed state segment?)",
                       object->size == 0 ? SegmentError::Cause::unfinished : SegmentError::Cause::invalid);
  // Never more than a segment: the size check below refuses any other size before a read.
  Mapping mapping = detail::map_read_only(name, *object, std::min<uint64_t>(object->size, sizeof(Segment)));
  const auto& h = *static_cast<const Header*>(mapping.address());
  const uint64_t magic = h.magic.load(std::memory_order_acquire);  // then the rest is complete
  if (magic == 0)
    throw SegmentError(name, "is not initialised yet (magic 0, expected " + detail::hex(kMagic) +
                                 "): the writer is starting or died while creating it; retry",
                       SegmentError::Cause::unfinished);
  if (magic != kMagic)
    throw SegmentError(name, "magic is " + detail::hex(magic) + ", expected " + detail::hex(kMagic) +
                                 " (not a cubed state segment)");
  detail::check_header(name, h, object->size);
  return mapping;
}

}  // namespace

SegmentReader::SegmentReader(std::string name, std::string writer_user, Mapping mapping) noexcept
    : name_(std::move(name)), writer_user_(std::move(writer_user)) {
  adopt(std::move(mapping));
}

void SegmentReader::adopt(Mapping mapping) noexcept {
  mapping_ = std::move(mapping);
  seg_ = static_cast<const Segment*>(mapping_.address());
  period_ns_ = seg_->header.period_ns;  // validated by map_validated
  writer_ = identify_process(static_cast<pid_t>(seg_->header.writer_pid));
  // The writer may have died before this open, its pid gone to a later process: identified now,
  // that one would pass for the writer for ever.
  writer_since_created_ = alive_since(writer_.pid, seg_->header.created_time_ns);
  state_stuck_.forget();
  stats_stuck_.forget();
}

WriterCheck SegmentReader::check_writer() const noexcept {
  if (writer_state() == WriterState::stopped) return WriterCheck::stopped;
  if (!writer_since_created_) return WriterCheck::gone;
  return check_process(writer_) == ProcessCheck::gone ? WriterCheck::gone : WriterCheck::alive;
}

SegmentReader SegmentReader::open(std::string name, std::string writer_user) {
  Mapping mapping = map_validated(name, writer_user);
  return SegmentReader(std::move(name), std::move(writer_user), std::move(mapping));
}

LivenessReport SegmentReader::liveness(int64_t now_ns) const noexcept {
  const WriterState ws = writer_state();
  State s{};
  const ReadResult r = read_state(s);
  LivenessReport rep{Liveness::running, -1, 0};
  if (r == ReadResult::ok && s.sample_seq != 0) {
    rep.age_ns = now_ns - s.publish_time_ns;
    rep.sample_seq = s.sample_seq;
  }
  if (ws == WriterState::stopped) rep.liveness = Liveness::stopped;
  else if (r == ReadResult::busy) rep.liveness = Liveness::busy;
  else if (s.sample_seq == 0) rep.liveness = Liveness::starting;
  else if (rep.age_ns > 2 * period_ns_ || rep.age_ns < -period_ns_) rep.liveness = Liveness::stale;
  return rep;
}

bool SegmentReader::generation_changed() const {
  try {
    const Mapping other = map_validated(name_, writer_user_);
    return static_cast<const Header*>(other.address())->generation != seg_->header.generation;
  } catch (const SegmentError&) {
    return false;  // no valid segment under the name (yet): nothing to switch to
  }
}

void SegmentReader::reopen() { adopt(map_validated(name_, writer_user_)); }

RingCursor SegmentReader::ring_cursor() const noexcept {
  State s{};
  const uint64_t newest = read_state(s) == ReadResult::ok ? s.sample_seq : 0;
  return {*this, newest + 1};
}

WaitResult SegmentReader::wait_for_new_sample(uint64_t last_seq, int64_t deadline_ns, State& out) const noexcept {
  const int64_t spin_until = monotonic_ns() + kWaitSpinNs;
  for (;;) {
    State s;
    if (read_state(s) == ReadResult::ok && s.sample_seq > last_seq) {
      out = s;
      return WaitResult::sample;
    }
    const int64_t now = monotonic_ns();
    if (now >= deadline_ns) return WaitResult::timeout;
    if (now >= spin_until) {
      const int64_t step = std::min(kWaitSleepNs, deadline_ns - now);
      const timespec ts{0, static_cast<long>(step)};
      ::nanosleep(&ts, nullptr);
    } else {
      detail::cpu_relax();
    }
  }
}

}  // namespace cubed::shm
