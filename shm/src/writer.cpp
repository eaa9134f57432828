#include <cubed/shm/writer.hpp>

#include <unistd.h>

#include <cstring>
#include <new>
#include <string>
#include <utility>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/segment_error.hpp>

#include "shm_object.hpp"
#include "validation.hpp"

namespace cubed::shm {

SegmentWriter SegmentWriter::create(std::string name, const WriterInfo& info, const std::string& lock_dir) {
  detail::check_segment_name(name);
  detail::check_period(name, "period_ns", info.period_ns);
  LockFile lock =
      detail::lock_writer(name, lock_dir, "expected no other cubed running (`systemctl status cubed`)");
  Mapping mapping = detail::create_object(
      name, sizeof(Segment),
      {offsetof(Header, writer_pid), offsetof(Header, created_time_ns), offsetof(Header, writer_state)});
  auto* seg = new (mapping.address()) Segment();  // value-init: every counter and word 0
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
  h.generation = detail::new_generation();
  h.period_ns = info.period_ns;
  h.flags = info.flags;
  h.created_time_ns = monotonic_ns();
  h.writer_state.store(static_cast<uint32_t>(WriterState::starting), std::memory_order_relaxed);
  // Last, with release: a reader that sees the magic (acquire) sees every field above.
  h.magic.store(kMagic, std::memory_order_release);
  return SegmentWriter(std::move(name), std::move(lock), std::move(mapping));
}

SegmentWriter::SegmentWriter(std::string name, LockFile lock, Mapping mapping) noexcept
    : name_(std::move(name)), lock_(std::move(lock)), mapping_(std::move(mapping)),
      seg_(static_cast<Segment*>(mapping_.address())), ring_seq_(new uint64_t[kRingCapacity]()) {}

SegmentWriter::SegmentWriter(SegmentWriter&& other) noexcept
    : name_(std::move(other.name_)), lock_(std::move(other.lock_)), mapping_(std::move(other.mapping_)),
      seg_(std::exchange(other.seg_, nullptr)), state_seq_(other.state_seq_), stats_seq_(other.stats_seq_),
      ring_seq_(std::move(other.ring_seq_)) {}

SegmentWriter::~SegmentWriter() {
  if (seg_ == nullptr) return;  // moved from
  mark_stopped();
  detail::remove_object(name_);  // before the lock goes: a new writer finds no leftover
}

void SegmentWriter::publish(const State& state) noexcept {
  static constexpr int16_t kNoRaw[kSensors][kAxes] = {};
  publish(state, kNoRaw);
}

void SegmentWriter::publish(const State& state, const int16_t (&raw)[kSensors][kAxes]) noexcept {
  RingSample r{};
  r.state = state;
  std::memcpy(r.raw, raw, sizeof r.raw);
  const std::size_t slot = state.sample_seq % kRingCapacity;
  seg_->ring[slot].store(r, ring_seq_[slot]);
  seg_->state.store(state, state_seq_);
}

void SegmentWriter::publish_stats(const Stats& stats) noexcept { seg_->stats.store(stats, stats_seq_); }

void SegmentWriter::set_running() noexcept {
  seg_->header.writer_state.store(static_cast<uint32_t>(WriterState::running), std::memory_order_release);
}

void SegmentWriter::mark_stopped() noexcept {
  seg_->header.writer_state.store(static_cast<uint32_t>(WriterState::stopped), std::memory_order_release);
}

}  // namespace cubed::shm
