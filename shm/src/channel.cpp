// The type-independent halves of Channel<T> (channel.hpp): creation under the single-writer
// lock, and the checked read-only open with every header check. Same rules as the state
// segment's writer and reader (shm_object.hpp): a live holder is refused, a dead one's leftover
// replaced, a squatter refused.
#include <cubed/shm/channel.hpp>

#include <algorithm>
#include <optional>
#include <string>

#include <cubed/shm/segment_error.hpp>

#include "shm_object.hpp"
#include "validation.hpp"
#include "writer_object.hpp"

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

// The header's layout fields and the value `layout` gives each, as for_each_layout_field
// (validation.hpp) for the state segment: the writer stores them, the reader checks them.
template <class F>
void for_each_channel_field(const ChannelLayout& layout, F&& f) {
  f("payload version", &ChannelHeader::payload_version, layout.payload_version);
  f("header size", &ChannelHeader::header_size, sizeof(ChannelHeader));
  f("payload size", &ChannelHeader::payload_size, layout.payload_size);
  f("slot size", &ChannelHeader::slot_size, layout.slot_size);
  f("slot offset", &ChannelHeader::slot_offset, layout.slot_offset);
  f("total size in header", &ChannelHeader::total_size, layout.total_size);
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
  for_each_channel_field(layout, [&](const char* field_name, auto field, uint64_t value) {
    expect(name, field_name, h.*field, value);
  });
  expect(name, "segment size", size, layout.total_size);
  check_writer_fields(name, h.writer_pid, h.generation, h.period_ns, h.writer_state.load(std::memory_order_acquire));
  return region;
}

}  // namespace

ChannelMapping create_channel(const std::string& name, const ChannelLayout& layout, int64_t period_ns,
                              const std::string& lock_dir) {
  WriterObject w = create_writer_object<ChannelHeader>(name, layout.total_size, period_ns, lock_dir,
                                                      "expected only one writer of this channel");
  return ChannelMapping{std::move(w.lock), std::move(w.mapping)};
}

void stamp_channel_header(ChannelHeader& h, const ChannelLayout& layout, int64_t period_ns) noexcept {
  h.abi_version = kChannelAbiVersion;
  h.payload_kind = layout.payload_kind;
  for_each_channel_field(layout, [&h](const char*, auto field, uint64_t value) { store_field(h, field, value); });
  stamp_writer(h, period_ns);
  publish_magic(h, kChannelMagic);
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
