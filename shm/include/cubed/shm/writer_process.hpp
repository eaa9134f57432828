#pragma once
// Is the process behind a segment's writer_pid still that writer? A reader asks when samples
// stop coming, to tell a writer that is merely late (alive, perhaps stopped by a signal or
// starved) from one that is gone (exited, killed, a zombie not yet reaped, or its pid reused
// by another process). From /proc/<pid>/stat (proc(5)): field 3 the state, field 22 the start
// time in clock ticks since boot, which tells a reused pid apart. Syscalls (open, read,
// close), no allocation: for a controller's late path, not for every cycle.
#include <sys/types.h>

#include <cstdint>

namespace cubed::shm {

enum class ProcessCheck : uint8_t {
  alive,    // exists, not a zombie, same start time (or none to compare)
  gone,     // no such process, a zombie or dead, or another process under the pid
  unknown,  // /proc did not say (not mounted, hidepid): fall back on kill(pid, 0)
};

struct ProcessIdentity {
  pid_t pid = 0;
  uint64_t start_time = 0;  // 0 = not known (the process was not visible when identified)
};

// The identity of pid now (start_time 0 if /proc does not show it).
[[nodiscard]] ProcessIdentity identify_process(pid_t pid) noexcept;
// Whether the process identified earlier is still the same, living process.
[[nodiscard]] ProcessCheck check_process(const ProcessIdentity& id) noexcept;
// Whether `pid` lives and has lived since before `since_ns` (CLOCK_MONOTONIC): the process that
// stamped a header at that time, not a later one that reuses its pid. Without /proc: kill(pid, 0).
[[nodiscard]] bool alive_since(pid_t pid, int64_t since_ns) noexcept;

// A late writer, or a lost one? (SegmentReader::check_writer, ChannelReader::check_writer)
enum class WriterCheck : uint8_t {
  alive,    // its process lives (it may be stopped by a signal or starved): merely late
  stopped,  // it marked the segment stopped: a clean shutdown
  gone,     // its process exited or was killed (a zombie counts), or the pid is another's
};
const char* to_string(WriterCheck c) noexcept;

}  // namespace cubed::shm
