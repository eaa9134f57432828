// The type-independent halves of Channel<T> (channel.hpp): creation under the single-writer
// lock, and the checked read-only open with every header check. Same rules as the state
// segment's writer and reader (shm_object.hpp): a live holder is refused, a dead one's leftover
// replaced, a squatter refused.
#include <cubed/shm/channel.hpp>

#include <unistd.h>

#include <algorithm>
#include <optional>
#include <string>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/segment_error.hpp>

#include "shm_object.hpp"
#include "validation.hpp"

namespace cubed::shm::detail {
namespace {

// The payload kind as its eight characters, for messages ("MOTORCMD").
std::string kind_text(uint64_t kind) {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    const char c = static_cast<char>((kind >> (8 * i)) & 0xFF);
    s += (c >= 0x20 && c < 0x7F) ? c : '?';
  }
  return s;
}

void expect(const std::string& name, const char* field, uint64_t found, uint64_t expected) {
  if (found != expected)
    throw SegmentError(name, std::string(field) + " is " + std::to_string(found) + ", expected " +
                                 std::to_string(expected) + " (writer and reader built from different versions?)");
}

// Opens, checks and maps read-only, then validates the header.
Mapping map_checked(const std::string& name, const ChannelLayout& layout, const std::string& writer_user) {
  check_segment_name(name);
  const std::optional<OpenedObject> object = open_trusted(name, writer_user);
  if (!object) throw SegmentError(name, "does not exist (is its writer running?)", SegmentError::Cause::absent);
  const uint64_t size = object->size;
  if (size < sizeof(ChannelHeader))  // 0: created, not yet sized (shm_object.cpp)
    throw SegmentError(name,
                       "size is " + std::to_string(size) + " bytes, expected " + std::to_string(layout.total_size) +
                           " (not a cubed channel?)",
                       size == 0 ? SegmentError::Cause::unfinished : SegmentError::Cause::invalid);
  // Never more than the channel: the size check below refuses any other size before a read.
  Mapping region = map_read_only(name, *object, std::min<uint64_t>(size, layout.total_size));
  const auto& h = *static_cast<const ChannelHeader*>(region.address());
  const uint64_t magic = h.magic.load(std::memory_order_acquire);  // then the rest is complete
  if (magic == 0)
    throw SegmentError(name, "is not initialised yet (magic 0): its writer is starting or died creating it; retry",
                       SegmentError::Cause::unfinished);
  if (magic != kChannelMagic)
    throw SegmentError(name, "magic is " + hex(magic) + ", expected " + hex(kChannelMagic) + " (not a cubed channel)");
  if (h.abi_version != kChannelAbiVersion)
    throw SegmentError(name, "channel ABI version is " + std::to_string(h.abi_version) + ", expected " +
                                 std::to_string(kChannelAbiVersion));
  if (h.payload_kind != layout.payload_kind)
    throw SegmentError(name, "carries " + kind_text(h.payload_kind) + " messages, expected " +
                                 kind_text(layout.payload_kind) + " (two channels' names swapped in the config?)");
  expect(name, "payload version", h.payload_version, layout.payload_version);
  expect(name, "header size", h.header_size, sizeof(ChannelHeader));
  expect(name, "payload size", h.payload_size, layout.payload_size);
  expect(name, "slot size", h.slot_size, layout.slot_size);
  expect(name, "slot offset", h.slot_offset, layout.slot_offset);
  expect(name, "total size in header", h.total_size, layout.total_size);
  expect(name, "segment size", size, layout.total_size);
  check_writer_fields(name, h.writer_pid, h.generation, h.period_ns, h.writer_state.load(std::memory_order_acquire));
  return region;
}

}  // namespace

ChannelMapping create_channel(const std::string& name, const ChannelLayout& layout, int64_t period_ns,
                              const std::string& lock_dir) {
  check_segment_name(name);
  check_period(name, "period_ns", period_ns);
  ChannelMapping m;
  m.lock = lock_writer(name, lock_dir, "expected only one writer of this channel");
  m.mapping = create_object(name, layout.total_size,
                            {offsetof(ChannelHeader, writer_pid), offsetof(ChannelHeader, created_time_ns),
                             offsetof(ChannelHeader, writer_state)});
  return m;
}

void stamp_channel_header(ChannelHeader& h, const ChannelLayout& layout, int64_t period_ns) noexcept {
  h.abi_version = kChannelAbiVersion;
  h.header_size = sizeof(ChannelHeader);
  h.payload_kind = layout.payload_kind;
  h.payload_version = layout.payload_version;
  h.payload_size = layout.payload_size;
  h.slot_size = layout.slot_size;
  h.slot_offset = layout.slot_offset;
  h.total_size = layout.total_size;
  h.writer_pid = ::getpid();
  h.generation = new_generation();
  h.period_ns = period_ns;
  h.created_time_ns = monotonic_ns();
  h.writer_state.store(static_cast<uint32_t>(WriterState::starting), std::memory_order_relaxed);
  h.magic.store(kChannelMagic, std::memory_order_release);  // last: readers see every field above
}

Mapping open_channel(const std::string& name, const ChannelLayout& layout, const std::string& writer_user) {
  return map_checked(name, layout, writer_user);
}

uint64_t channel_generation(const std::string& name, const ChannelLayout& layout,
                            const std::string& writer_user) noexcept {
  try {
    const Mapping r = map_checked(name, layout, writer_user);
    return static_cast<const ChannelHeader*>(r.address())->generation;
  } catch (...) {
    return 0;
  }
}

void remove_channel(const std::string& name) noexcept { remove_object(name); }

}  // namespace cubed::shm::detail
