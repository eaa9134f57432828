#include <cubed/shm/writer_process.hpp>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

namespace cubed::shm {
namespace {

struct Stat {
  bool read = false;  // /proc/<pid>/stat could be read
  bool exists = false;
  char state = '?';
  uint64_t start_time = 0;
};

Stat read_stat(pid_t pid) noexcept {
  Stat st;
  if (pid <= 0) {
    st.read = true;
    return st;
  }
  char path[32];
  std::snprintf(path, sizeof path, "/proc/%d/stat", static_cast<int>(pid));
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    // ENOENT: no such process (or /proc is not mounted: then /proc/self is missing too).
    st.read = errno == ENOENT && ::access("/proc/self/stat", R_OK) == 0;
    return st;
  }
  char buf[512];
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) {
    st.read = n == 0 || errno == ESRCH;  // the process went away between open and read
    return st;
  }
  buf[n] = '\0';
  // "pid (comm) S ppid ...": comm may hold spaces and parentheses; the last ')' ends it.
  const char* p = std::strrchr(buf, ')');
  if (p == nullptr || p[1] != ' ') return st;
  p += 2;
  st.read = true;
  st.exists = true;
  st.state = *p;
  // Field 3 is the state; the start time is field 22, 19 fields further on.
  for (int field = 3; field < 22 && *p != '\0'; ++field) {
    p = std::strchr(p, ' ');
    if (p == nullptr) return st;
    ++p;
  }
  st.start_time = std::strtoull(p, nullptr, 10);
  return st;
}

}  // namespace

ProcessIdentity identify_process(pid_t pid) noexcept {
  const Stat st = read_stat(pid);
  return {pid, st.exists ? st.start_time : 0};
}

bool alive_since(pid_t pid, int64_t since_ns) noexcept {
  if (pid <= 0) return false;
  const Stat st = read_stat(pid);
  if (!st.read) return ::kill(pid, 0) == 0 || errno == EPERM;
  if (!st.exists || st.state == 'Z' || st.state == 'X' || st.state == 'x') return false;
  // The start time counts clock ticks since boot (CLOCK_BOOTTIME); `since_ns` is CLOCK_MONOTONIC.
  timespec mono{}, boot{};
  ::clock_gettime(CLOCK_MONOTONIC, &mono);
  ::clock_gettime(CLOCK_BOOTTIME, &boot);
  const auto ns = [](const timespec& t) { return static_cast<int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec; };
  const long tick_hz = ::sysconf(_SC_CLK_TCK);
  if (tick_hz <= 0) return true;
  const int64_t tick_ns = 1'000'000'000 / tick_hz;
  const auto started_ns = static_cast<int64_t>(st.start_time) * tick_ns;
  // since_ns comes from a header any writer filled in: compared without adding to it, so no
  // value of it can overflow (the slack, the clocks' offset and two ticks, is small).
  const int64_t slack_ns = (ns(boot) - ns(mono)) + 2 * tick_ns;
  return started_ns - slack_ns <= since_ns;
}

ProcessCheck check_process(const ProcessIdentity& id) noexcept {
  const Stat st = read_stat(id.pid);
  if (!st.read) {
    if (id.pid <= 0) return ProcessCheck::gone;
    // No /proc view: kill(2) with signal 0 checks existence (EPERM: it exists, not ours).
    if (::kill(id.pid, 0) == 0 || errno == EPERM) return ProcessCheck::unknown;
    return ProcessCheck::gone;
  }
  if (!st.exists) return ProcessCheck::gone;
  if (st.state == 'Z' || st.state == 'X' || st.state == 'x') return ProcessCheck::gone;  // dead, not yet reaped
  if (id.start_time != 0 && st.start_time != id.start_time) return ProcessCheck::gone;  // the pid was reused
  return ProcessCheck::alive;
}

const char* to_string(WriterCheck c) noexcept {
  switch (c) {
    case WriterCheck::alive: return "alive";
    case WriterCheck::stopped: return "stopped";
    case WriterCheck::gone: return "gone";
  }
  return "unknown";
}

}  // namespace cubed::shm
