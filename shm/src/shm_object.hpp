#pragma once
// Internal (not installed): how the segment's and the channels' writers and readers open a
// shared-memory object, so that no neighbour can hang, redirect or impersonate it.
//   - Every open is O_NONBLOCK (a FIFO squatting a name cannot hang it) and O_NOFOLLOW (glibc's
//     shm_open adds it, and O_CLOEXEC); what was opened is checked with fstat before it is
//     mapped or trusted.
//   - A reader trusts an object only if it is a regular file, owned by root, by the reader's own
//     user or by the writer's user the caller names, and writable by its owner alone.
//   - A writer's exclusion is a lock file in its own directory (writer.hpp, default_lock_dir),
//     which readers cannot open; never a lock on the object, which every reader can take.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <cubed/shm/mapping.hpp>

namespace cubed::shm::detail {

[[nodiscard]] std::string hex(uint64_t v);
// Differs at every start (kernel randomness, the wall clock and the pid); never 0.
[[nodiscard]] uint64_t new_generation();

struct OpenedObject {
  FileDescriptor fd;
  uint64_t size = 0;
};
// Opens `name` read-only and checks it (above). nullopt if nothing has the name; throws
// SegmentError naming the object, what it is and what was expected otherwise.
[[nodiscard]] std::optional<OpenedObject> open_trusted(const std::string& name, const std::string& writer_user);
// Maps the first `length` bytes of an opened object read-only.
[[nodiscard]] Mapping map_read_only(const std::string& name, const OpenedObject& object, std::size_t length);

// The writer's lock: <lock_dir or default_lock_dir()>/<name without "/">.lock, a regular file of
// this user, mode 0600, flock(LOCK_EX) for as long as the returned LockFile lives, holding the
// writer's pid; removed when it is released. A live holder is refused (naming its pid, the
// file, and `if_held`).
[[nodiscard]] LockFile lock_writer(const std::string& name, const std::string& lock_dir, const char* if_held);
// Where a header keeps what a writer stamps about itself (its pid, CLOCK_MONOTONIC creation
// time, WriterState), so that a leftover can be told from a live writer's object.
struct WriterStamp {
  std::size_t pid_offset, created_offset, state_offset;
};
// With the lock held: removes what a dead writer left under `name`, refusing anything that is
// not a regular file of this user, and an object whose writer still lives (one that took its
// lock in another directory: started outside its unit), then creates the object afresh (mode
// 0640 whatever the umask), sizes and maps it read-write. Throws SegmentError.
[[nodiscard]] Mapping create_object(const std::string& name, std::size_t size, const WriterStamp& stamp);
void remove_object(const std::string& name) noexcept;

}  // namespace cubed::shm::detail
