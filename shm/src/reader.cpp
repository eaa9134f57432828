#include <cubed/shm/reader.hpp>

#include <grp.h>
#include <sys/stat.h>
#include <time.h>

#include <cerrno>

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

#include <boost/interprocess/exceptions.hpp>
#include <boost/interprocess/shared_memory_object.hpp>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/segment_error.hpp>

#include "validation.hpp"

namespace bip = boost::interprocess;

namespace cubed::shm {
namespace {

std::string hex(uint64_t v) {
  char buf[19];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// EACCES: who may read it, and what makes this user one of them. POSIX shm lives in /dev/shm.
std::string permission_hint(const std::string& name) {
  struct stat st {};
  if (::stat(("/dev/shm" + name).c_str(), &st) != 0)
    return "Permission denied (expected mode 0640 and this user in the service's group)";
  const group* g = ::getgrgid(st.st_gid);
  const std::string group_name = g != nullptr ? g->gr_name : std::to_string(st.st_gid);
  char mode[8];
  std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
  return std::string("Permission denied: it is mode ") + mode + ", group " + group_name +
         ", and this user is not in that group; add it (`sudo usermod -aG " + group_name +
         " $USER`, then log in again)";
}

// Maps `name` read-only and validates it; the checks run on a read-only mapping, so a
// garbage segment can be refused but never damaged.
bip::mapped_region map_validated(const std::string& name) {
  detail::check_segment_name(name);
  bip::shared_memory_object shm;
  try {
    shm = bip::shared_memory_object(bip::open_only, name.c_str(), bip::read_only);
  } catch (const bip::interprocess_exception& e) {
    if (e.get_error_code() == bip::not_found_error)
      throw SegmentError(name, "does not exist (is cubed running? `systemctl status cubed`)");
    if (e.get_native_error() == EACCES) throw SegmentError(name, permission_hint(name));
    throw SegmentError(name, std::string("cannot open it read-only: ") + e.what() +
                                 " (expected mode 0640 and this user in the service's group)");
  }
  bip::offset_t size = 0;
  if (!shm.get_size(size) || size < static_cast<bip::offset_t>(sizeof(Header)))
    throw SegmentError(name, "size is " + std::to_string(size) + " bytes, expected " +
                                 std::to_string(sizeof(Segment)) + " (not a cubed state segment?)");
  bip::mapped_region region(shm, bip::read_only);  // the whole segment, whatever its size
  const auto& h = *static_cast<const Header*>(region.get_address());
  const uint64_t magic = h.magic.load(std::memory_order_acquire);  // then the rest is complete
  if (magic == 0)
    throw SegmentError(name, "is not initialised yet (magic 0, expected " + hex(kMagic) +
                                 "): the writer is starting or died while creating it; retry");
  if (magic != kMagic)
    throw SegmentError(name, "magic is " + hex(magic) + ", expected " + hex(kMagic) +
                                 " (not a cubed state segment)");
  detail::check_header(name, h, static_cast<uint64_t>(size));
  return region;
}

}  // namespace

SegmentReader::SegmentReader(std::string name, bip::mapped_region region) noexcept
    : name_(std::move(name)), region_(std::move(region)),
      seg_(static_cast<const Segment*>(region_.get_address())),
      writer_(identify_process(static_cast<pid_t>(seg_->header.writer_pid))) {}

const char* to_string(WriterCheck c) noexcept {
  switch (c) {
    case WriterCheck::alive: return "alive";
    case WriterCheck::stopped: return "stopped";
    case WriterCheck::gone: return "gone";
  }
  return "unknown";
}

WriterCheck SegmentReader::check_writer() const noexcept {
  if (writer_state() == WriterState::stopped) return WriterCheck::stopped;
  return check_process(writer_) == ProcessCheck::gone ? WriterCheck::gone : WriterCheck::alive;
}

SegmentReader SegmentReader::open(std::string name) {
  bip::mapped_region region = map_validated(name);
  return SegmentReader(std::move(name), std::move(region));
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
  else if (rep.age_ns > 2 * seg_->header.period_ns) rep.liveness = Liveness::stale;
  return rep;
}

bool SegmentReader::generation_changed() const {
  try {
    const bip::mapped_region other = map_validated(name_);
    return static_cast<const Header*>(other.get_address())->generation != seg_->header.generation;
  } catch (const SegmentError&) {
    return false;  // no valid segment under the name (yet): nothing to switch to
  }
}

void SegmentReader::reopen() {
  region_ = map_validated(name_);
  seg_ = static_cast<const Segment*>(region_.get_address());
  writer_ = identify_process(static_cast<pid_t>(seg_->header.writer_pid));
}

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
