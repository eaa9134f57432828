#pragma once
// Internal: what the state segment's writer (writer.cpp) and a channel's writer (channel.cpp) do
// alike when they start: check the name and the period, take the single-writer lock, create the
// object, and stamp who wrote it. Header is Header or ChannelHeader: both keep writer_pid,
// generation, period_ns, created_time_ns, writer_state and magic, which the readers check.
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/layout.hpp>
#include <cubed/shm/mapping.hpp>

#include "shm_object.hpp"
#include "validation.hpp"

namespace cubed::shm::detail {

struct WriterObject {
  LockFile lock;  // held for the writer's life
  Mapping mapping;
};

// Throws SegmentError naming `name` (a bad name or period, a live writer, a squatter).
template <class Header>
[[nodiscard]] WriterObject create_writer_object(const std::string& name, std::size_t size, int64_t period_ns,
                                                const std::string& lock_dir, const char* if_held) {
  check_segment_name(name);
  check_period(name, "period_ns", period_ns);
  WriterObject w;
  w.lock = lock_writer(name, lock_dir, if_held);
  w.mapping = create_object(name, size,
                            {offsetof(Header, writer_pid), offsetof(Header, created_time_ns), offsetof(Header, writer_state)});
  return w;
}

// The writer's identity (pid, a new generation, creation time), its period and the state
// `starting`, into a freshly constructed header, after its layout fields.
template <class Header>
void stamp_writer(Header& h, int64_t period_ns) {
  h.writer_pid = ::getpid();
  h.generation = new_generation();
  h.period_ns = period_ns;
  h.created_time_ns = monotonic_ns();
  h.writer_state.store(static_cast<uint32_t>(WriterState::starting), std::memory_order_relaxed);
}

// Last, with release: a reader that sees the magic (acquire) sees every field stored before it.
template <class Header>
void publish_magic(Header& h, uint64_t magic) noexcept {
  h.magic.store(magic, std::memory_order_release);
}

}  // namespace cubed::shm::detail
