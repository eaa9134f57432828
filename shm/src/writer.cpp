#include <cubed/shm/writer.hpp>

#include <cstring>
#include <new>
#include <string>
#include <utility>

#include <cubed/shm/segment_error.hpp>

#include "shm_object.hpp"
#include "validation.hpp"
#include "writer_object.hpp"

namespace cubed::shm {

SegmentWriter SegmentWriter::create(std::string name, const WriterInfo& info, const std::string& lock_dir) {
  detail::WriterObject w = detail::create_writer_object<Header>(
      name, sizeof(Segment), info.period_ns, lock_dir, "expected no other cubed running (`systemctl status cubed`)");
  auto* seg = new (w.mapping.address()) Segment();  // value-init: every counter and word 0
  Header& h = seg->header;
  h.abi_version = kAbiVersion;
  detail::for_each_layout_field(
      [&h](const char*, auto field, uint64_t value) { detail::store_field(h, field, value); });
  h.flags = info.flags;
  detail::stamp_writer(h, info.period_ns);
  detail::publish_magic(h, kMagic);
  return SegmentWriter(std::move(name), std::move(w.lock), std::move(w.mapping));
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

void SegmentWriter::publish(const State& state, const int16_t (&raw)[kSensors][kAxes],
                            const CycleTiming& timing) noexcept {
  RingSample r{};
  r.state = state;
  std::memcpy(r.raw, raw, sizeof r.raw);
  r.timing = timing;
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
