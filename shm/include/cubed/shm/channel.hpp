#pragma once
// Channel<T>: a small single-writer POSIX shared-memory segment holding one Seqlock<T>, for
// messages that are not the estimator's state: the controller's motor command (written by
// cube-balancer, read by the simulated motor driver inside cubed) and the motor driver's
// report (the other way). The same rules as the state segment (README.md, layout.hpp):
//   - a header with magic, ABI version, payload kind/version/size, writer pid, generation,
//     period; a reader refuses anything else with a SegmentError saying what differs;
//   - the writer creates the segment (mode 0640: its user alone writes it) and holds its lock
//     file (writer.hpp, <lock dir>/<name>.lock) for its lifetime: a second live writer is
//     refused (naming the holder's pid), a dead writer's leftover (kill -9) is replaced with a
//     new generation; the sequence counter lives in the writer's own memory;
//   - readers check the object before they trust it (a regular file owned by root, the reader's
//     user or the channel's writer user, writable by its owner alone), map it read-only, and
//     check the header's period; publish() and read() are noexcept, allocation- and syscall-free.
// Liveness is the payload's business: a message carries its own write time (heartbeat).
//
// T must be trivially copyable and declare `static constexpr uint64_t kChannelKind` (what it
// is, e.g. channel_kind("MOTORCMD")) and `static constexpr uint32_t kChannelVersion` (bump it
// whenever T's layout changes). It may declare `static constexpr const char* kWriterUser`, the
// user its writer runs as, which readers trust besides root and themselves.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include <cubed/shm/layout.hpp>
#include <cubed/shm/mapping.hpp>
#include <cubed/shm/seqlock.hpp>
#include <cubed/shm/writer_process.hpp>

namespace cubed::shm {

inline constexpr uint64_t kChannelMagic = 0x4e48434445425543ULL;  // "CUBEDCHN" in little-endian bytes
inline constexpr uint32_t kChannelAbiVersion = 1;

// Eight characters as a little-endian word, so a hex dump of the header reads the name.
[[nodiscard]] consteval uint64_t channel_kind(std::string_view eight) {
  if (eight.size() != 8) throw "channel_kind takes exactly 8 characters";
  uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= uint64_t{static_cast<unsigned char>(eight[i])} << (8 * i);
  return v;
}

struct ChannelHeader {
  std::atomic<uint64_t> magic;  // kChannelMagic, stored (release) last when the segment is ready
  uint32_t abi_version;         // kChannelAbiVersion
  uint32_t header_size;         // sizeof(ChannelHeader)
  uint64_t payload_kind;        // T::kChannelKind
  uint32_t payload_version;     // T::kChannelVersion
  uint32_t payload_size;        // sizeof(T)
  uint32_t slot_size;           // sizeof(Seqlock<T>)
  uint32_t reserved0;
  uint64_t slot_offset;         // offsetof(ChannelSegment<T>, slot)
  uint64_t total_size;          // sizeof(ChannelSegment<T>)
  int64_t writer_pid;
  uint64_t generation;          // new random value every time a writer creates the segment
  int64_t period_ns;            // the writer's nominal publish period
  int64_t created_time_ns;      // CLOCK_MONOTONIC
  std::atomic<uint32_t> writer_state;  // WriterState (starting until the first publish)
  uint32_t reserved1;
};
static_assert(std::is_standard_layout_v<ChannelHeader>);
static_assert(sizeof(ChannelHeader) == 96);

template <class T>
struct ChannelSegment {
  ChannelHeader header;
  Seqlock<T> slot;
};

// What a writer stamps and a reader expects, for one payload type.
struct ChannelLayout {
  uint64_t payload_kind;
  uint32_t payload_version;
  uint32_t payload_size;
  uint32_t slot_size;
  uint64_t slot_offset;
  uint64_t total_size;
};

template <class T>
[[nodiscard]] constexpr ChannelLayout channel_layout_of() noexcept {
  static_assert(std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T>);
  static_assert(std::is_standard_layout_v<ChannelSegment<T>>);
  return {T::kChannelKind, T::kChannelVersion, static_cast<uint32_t>(sizeof(T)),
          static_cast<uint32_t>(sizeof(Seqlock<T>)), offsetof(ChannelSegment<T>, slot),
          sizeof(ChannelSegment<T>)};
}

// The user a reader of T trusts as its writer (besides root and itself): T::kWriterUser, or
// none if T names none.
template <class T>
[[nodiscard]] constexpr const char* channel_writer_user() noexcept {
  if constexpr (requires { T::kWriterUser; }) return T::kWriterUser;
  else return "";
}

namespace detail {
// The type-independent halves (src/channel.cpp). All throw SegmentError naming the channel.
struct ChannelMapping {
  LockFile lock;  // holds the writer's lock
  Mapping mapping;
};
// Takes the lock, refuses a live writer, replaces a dead one's leftover, creates, sizes, maps.
ChannelMapping create_channel(const std::string& name, const ChannelLayout& layout, int64_t period_ns,
                              const std::string& lock_dir);
// Fills the header of a freshly constructed segment; the magic last, with release.
void stamp_channel_header(ChannelHeader& h, const ChannelLayout& layout, int64_t period_ns) noexcept;
// Opens and checks the object, maps it read-only, checks magic, ABI version, layout against
// `layout` and the header's values.
Mapping open_channel(const std::string& name, const ChannelLayout& layout, const std::string& writer_user);
// The generation of a valid channel under `name`, or 0 if there is none.
uint64_t channel_generation(const std::string& name, const ChannelLayout& layout,
                            const std::string& writer_user) noexcept;
void remove_channel(const std::string& name) noexcept;
}  // namespace detail

template <class T>
class ChannelWriter {
 public:
  // Throws SegmentError (bad name or period, held by a live writer — naming its pid —, the name
  // or the lock file taken by something else, create/map failed). `lock_dir` "" is
  // default_lock_dir() (writer.hpp).
  [[nodiscard]] static ChannelWriter create(std::string name, int64_t period_ns, const std::string& lock_dir = {}) {
    constexpr ChannelLayout layout = channel_layout_of<T>();
    detail::ChannelMapping m = detail::create_channel(name, layout, period_ns, lock_dir);
    auto* seg = new (m.mapping.address()) ChannelSegment<T>();  // every word and counter 0
    detail::stamp_channel_header(seg->header, layout, period_ns);
    return ChannelWriter(std::move(name), std::move(m), seg);
  }

  ChannelWriter(ChannelWriter&& o) noexcept
      : name_(std::move(o.name_)), mapping_(std::move(o.mapping_)), seg_(std::exchange(o.seg_, nullptr)),
        seq_(o.seq_), running_(o.running_) {}
  ChannelWriter& operator=(ChannelWriter&&) = delete;
  ChannelWriter(const ChannelWriter&) = delete;
  ChannelWriter& operator=(const ChannelWriter&) = delete;
  // Marks the channel stopped and unlinks it; readers still mapping it see "stopped".
  ~ChannelWriter() {
    if (seg_ == nullptr) return;
    mark_stopped();
    detail::remove_channel(name_);
  }

  void publish(const T& value) noexcept {
    seg_->slot.store(value, seq_);
    if (!running_) {
      seg_->header.writer_state.store(static_cast<uint32_t>(WriterState::running), std::memory_order_release);
      running_ = true;
    }
  }
  void mark_stopped() noexcept {
    seg_->header.writer_state.store(static_cast<uint32_t>(WriterState::stopped), std::memory_order_release);
  }

  [[nodiscard]] const ChannelHeader& header() const noexcept { return seg_->header; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  ChannelWriter(std::string name, detail::ChannelMapping m, ChannelSegment<T>* seg) noexcept
      : name_(std::move(name)), mapping_(std::move(m)), seg_(seg) {}

  std::string name_;
  detail::ChannelMapping mapping_;
  ChannelSegment<T>* seg_ = nullptr;
  uint64_t seq_ = 0;  // the writer's own copy of the slot's counter
  bool running_ = false;
};

template <class T>
class ChannelReader {
 public:
  // Throws SegmentError: missing, not permitted, not a regular file, owned by another user
  // than root, this one or `writer_user`, not initialised, wrong magic/ABI/kind/layout, a
  // header value out of range.
  [[nodiscard]] static ChannelReader open(std::string name, std::string writer_user = channel_writer_user<T>()) {
    Mapping m = detail::open_channel(name, channel_layout_of<T>(), writer_user);
    return ChannelReader(std::move(name), std::move(writer_user), std::move(m));
  }

  ChannelReader(ChannelReader&&) noexcept = default;
  ChannelReader& operator=(ChannelReader&&) noexcept = default;

  // No syscall, no allocation; busy if the writer stayed mid-write for `budget_ns` (or died in
  // a write), and then busy at once while the counter stays at that odd value (StuckCounter).
  [[nodiscard]] ReadResult read(T& out, int64_t budget_ns = kDefaultReadBudgetNs) const noexcept {
    return seg_->slot.load(out, stuck_, budget_ns);
  }
  // The seqlock counter: 0 = nothing published yet; it advances by 2 per publish.
  [[nodiscard]] uint64_t sequence() const noexcept { return seg_->slot.sequence(); }
  [[nodiscard]] WriterState writer_state() const noexcept {
    return static_cast<WriterState>(seg_->header.writer_state.load(std::memory_order_acquire));
  }
  [[nodiscard]] const ChannelHeader& header() const noexcept { return seg_->header; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] bool mapped_read_only() const noexcept { return !mapping_.writable(); }

  // Is this channel's writer alive? Its writer_state, then its process: the header's pid lives
  // and has lived since the channel was created (alive_since, writer_process.hpp: a killed
  // writer, a zombie or a reused pid is gone). A writer killed with SIGKILL leaves its channel
  // "running" with its last message readable for ever: a monitor asks this before it shows that
  // message as current. Syscalls (/proc), no allocation: not for every cycle of a real-time loop.
  [[nodiscard]] WriterCheck check_writer() const noexcept {
    if (writer_state() == WriterState::stopped) return WriterCheck::stopped;
    return alive_since(static_cast<pid_t>(seg_->header.writer_pid), seg_->header.created_time_ns) ? WriterCheck::alive
                                                                                                  : WriterCheck::gone;
  }

  // A valid channel of another generation exists under the name (a restarted writer).
  // Opens the name: syscalls, for a stale path or a helper thread only.
  [[nodiscard]] bool generation_changed() const noexcept {
    const uint64_t g = detail::channel_generation(name_, channel_layout_of<T>(), writer_user_);
    return g != 0 && g != seg_->header.generation;
  }

 private:
  ChannelReader(std::string name, std::string writer_user, Mapping mapping) noexcept
      : name_(std::move(name)), writer_user_(std::move(writer_user)), mapping_(std::move(mapping)),
        seg_(static_cast<const ChannelSegment<T>*>(mapping_.address())) {}

  std::string name_;
  std::string writer_user_;
  Mapping mapping_;
  const ChannelSegment<T>* seg_ = nullptr;
  mutable StuckCounter stuck_;  // this reader's own
};

}  // namespace cubed::shm
