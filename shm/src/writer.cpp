#include <cubed/shm/writer.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/random.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <new>
#include <string>
#include <utility>

#include <boost/interprocess/exceptions.hpp>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/segment_error.hpp>

#include "validation.hpp"

namespace bip = boost::interprocess;

namespace cubed::shm {
namespace {

int fd_of(const bip::shared_memory_object& shm) { return shm.get_mapping_handle().handle; }

// The pid stamped in a live writer's header, for the "held by" message; 0 if unreadable.
int64_t holder_pid(const bip::shared_memory_object& shm) {
  bip::offset_t size = 0;
  if (!shm.get_size(size) || size < static_cast<bip::offset_t>(sizeof(Header))) return 0;
  const bip::mapped_region r(shm, bip::read_only, 0, sizeof(Header));
  return static_cast<const Header*>(r.get_address())->writer_pid;
}

// If a segment of this name exists: refuse if its writer lives (it holds the flock), else
// remove the dead writer's leftover so the new writer starts with a fresh generation.
void remove_leftover(const std::string& name) {
  bip::shared_memory_object old;
  try {
    old = bip::shared_memory_object(bip::open_only, name.c_str(), bip::read_only);
  } catch (const bip::interprocess_exception&) {
    return;  // no segment: nothing to take over (permission problems surface at create)
  }
  if (::flock(fd_of(old), LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err == EWOULDBLOCK)
      throw SegmentError(name, "already held by a live writer (pid " +
                                   std::to_string(holder_pid(old)) +
                                   "); expected no other cubed running (`systemctl status cubed`)");
    throw SegmentError(name, std::string("flock failed: ") + std::strerror(err));
  }
  bip::shared_memory_object::remove(name.c_str());  // our lock dies with `old`
}

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Differs at every start: kernel randomness, mixed with wall-clock ns and the pid so a
// failing getrandom still yields a new value.
uint64_t new_generation() {
  uint64_t random = 0;
  if (::getrandom(&random, sizeof random, GRND_NONBLOCK) != static_cast<ssize_t>(sizeof random))
    random = 0;
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  const uint64_t wall = static_cast<uint64_t>(ts.tv_sec) * 1'000'000'000ULL + static_cast<uint64_t>(ts.tv_nsec);
  const uint64_t g = splitmix64(random ^ splitmix64(wall ^ (static_cast<uint64_t>(::getpid()) << 40)));
  return g == 0 ? 1 : g;
}

}  // namespace

SegmentWriter SegmentWriter::create(std::string name, const WriterInfo& info) {
  detail::check_segment_name(name);
  if (info.period_ns <= 0)
    throw SegmentError(name, "period_ns is " + std::to_string(info.period_ns) + ", expected > 0");
  remove_leftover(name);

  bip::shared_memory_object shm;
  try {
    bip::permissions perm;
    perm.set_permissions(0640);  // owner writes, the cubed group reads (controllers, cubestat)
    shm = bip::shared_memory_object(bip::create_only, name.c_str(), bip::read_write, perm);
  } catch (const bip::interprocess_exception& e) {
    throw SegmentError(name, std::string("cannot create it: ") + e.what() +
                                 " (another writer started at the same moment, or no permission on /dev/shm)");
  }
  if (::flock(fd_of(shm), LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    bip::shared_memory_object::remove(name.c_str());
    throw SegmentError(name, std::string("cannot lock the new segment: ") + std::strerror(err));
  }
  bip::mapped_region region;
  try {
    shm.truncate(static_cast<bip::offset_t>(sizeof(Segment)));
    region = bip::mapped_region(shm, bip::read_write, 0, sizeof(Segment));
  } catch (const bip::interprocess_exception& e) {
    bip::shared_memory_object::remove(name.c_str());
    throw SegmentError(name, "cannot size or map " + std::to_string(sizeof(Segment)) + " bytes: " + e.what());
  }

  auto* seg = new (region.get_address()) Segment();  // value-init: every counter and word 0
  Header& h = seg->header;
  const detail::ExpectedLayout e;
  h.abi_version = kAbiVersion;
  h.header_size = e.header_size;
  h.state_block_size = e.state_block_size;
  h.stats_block_size = e.stats_block_size;
  h.histograms_size = e.histograms_size;
  h.ring_slot_size = e.ring_slot_size;
  h.ring_capacity = e.ring_capacity;
  h.state_offset = e.state_offset;
  h.stats_offset = e.stats_offset;
  h.histograms_offset = e.histograms_offset;
  h.ring_offset = e.ring_offset;
  h.total_size = e.total_size;
  h.writer_pid = ::getpid();
  h.generation = new_generation();
  h.period_ns = info.period_ns;
  h.flags = info.flags;
  h.created_time_ns = monotonic_ns();
  h.writer_state.store(static_cast<uint32_t>(WriterState::starting), std::memory_order_relaxed);
  // Last, with release: a reader that sees the magic (acquire) sees every field above.
  h.magic.store(kMagic, std::memory_order_release);
  return SegmentWriter(std::move(name), std::move(shm), std::move(region));
}

SegmentWriter::SegmentWriter(std::string name, bip::shared_memory_object shm, bip::mapped_region region) noexcept
    : name_(std::move(name)), shm_(std::move(shm)), region_(std::move(region)),
      seg_(static_cast<Segment*>(region_.get_address())) {}

SegmentWriter::SegmentWriter(SegmentWriter&& other) noexcept
    : name_(std::move(other.name_)), shm_(std::move(other.shm_)), region_(std::move(other.region_)),
      seg_(std::exchange(other.seg_, nullptr)) {}

SegmentWriter::~SegmentWriter() {
  if (seg_ == nullptr) return;  // moved from
  mark_stopped();
  bip::shared_memory_object::remove(name_.c_str());
}

void SegmentWriter::publish(const State& state) noexcept {
  static constexpr int16_t kNoRaw[kSensors][kAxes] = {};
  publish(state, kNoRaw);
}

void SegmentWriter::publish(const State& state, const int16_t (&raw)[kSensors][kAxes]) noexcept {
  RingSample r{};
  r.sample_seq = state.sample_seq;
  r.edge_time_ns = state.edge_time_ns;
  r.publish_time_ns = state.publish_time_ns;
  r.phi = state.phi;
  r.phi_dot = state.phi_dot;
  r.phi_ddot = state.phi_ddot;
  r.theta = state.theta;
  r.wheel_speed_rad_s = state.wheel_speed_rad_s;
  r.motor_torque_nm = state.motor_torque_nm;
  r.status = state.status;
  std::memcpy(r.raw, raw, sizeof r.raw);
  seg_->ring[state.sample_seq % kRingCapacity].store(r);
  seg_->state.store(state);
}

void SegmentWriter::publish_stats(const Stats& stats) noexcept { seg_->stats.store(stats); }

void SegmentWriter::set_running() noexcept {
  seg_->header.writer_state.store(static_cast<uint32_t>(WriterState::running), std::memory_order_release);
}

void SegmentWriter::mark_stopped() noexcept {
  seg_->header.writer_state.store(static_cast<uint32_t>(WriterState::stopped), std::memory_order_release);
}

}  // namespace cubed::shm
