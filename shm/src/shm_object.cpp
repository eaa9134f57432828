#include "shm_object.hpp"

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include <cubed/shm/layout.hpp>
#include <cubed/shm/segment_error.hpp>
#include <cubed/shm/writer.hpp>
#include <cubed/shm/writer_process.hpp>

namespace cubed::shm {

void LockFile::release() noexcept {
  if (fd_.valid() && !path_.empty()) (void)::unlink(path_.c_str());  // still locked: see lock_writer
  path_.clear();
  fd_.reset();
}

void FileDescriptor::reset() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void Mapping::reset() noexcept {
  if (address_ != nullptr) ::munmap(address_, size_);
  address_ = nullptr;
  size_ = 0;
}

std::string default_lock_dir() {
  for (const char* var : {"RUNTIME_DIRECTORY", "XDG_RUNTIME_DIR"}) {
    const char* v = std::getenv(var);
    if (v == nullptr || *v == '\0') continue;
    const std::string dirs(v);
    return dirs.substr(0, dirs.find(':'));  // systemd lists several RuntimeDirectory= with ':'
  }
  return "/tmp";
}

namespace detail {
namespace {

std::string path_of(const std::string& name) { return "/dev/shm" + name; }

std::string errno_text(int err) { return std::strerror(err); }

const char* file_type(mode_t mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

std::string mode_text(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

std::string user_text(uid_t uid) {
  passwd pw{};
  passwd* found = nullptr;
  char buf[1024];
  const std::string id = "uid " + std::to_string(uid);
  if (::getpwuid_r(uid, &pw, buf, sizeof buf, &found) == 0 && found != nullptr) return id + " (" + pw.pw_name + ")";
  return id;
}

// A user name, or a numeric uid (as systemd's User= takes it).
std::optional<uid_t> uid_of(const std::string& user) {
  if (user.empty()) return std::nullopt;
  if (user.find_first_not_of("0123456789") == std::string::npos && user.size() < 10)
    return static_cast<uid_t>(std::stoul(user));
  passwd pw{};
  passwd* found = nullptr;
  char buf[1024];
  if (::getpwnam_r(user.c_str(), &pw, buf, sizeof buf, &found) != 0 || found == nullptr) return std::nullopt;
  return pw.pw_uid;
}

// EACCES: who may read it, and what makes this user one of them.
std::string permission_hint(const std::string& name) {
  struct stat st {};
  if (::stat(path_of(name).c_str(), &st) != 0)
    return "Permission denied (expected mode 0640 and this user in the writer's group)";
  const group* g = ::getgrgid(st.st_gid);
  const std::string group_name = g != nullptr ? g->gr_name : std::to_string(st.st_gid);
  return "Permission denied: it is mode " + mode_text(st.st_mode) + ", group " + group_name +
         ", and this user is not in that group; add it (`sudo usermod -aG " + group_name +
         " $USER`, then log in again)";
}

[[noreturn]] void refuse_squatter(const std::string& name, const std::string& what) {
  throw SegmentError(name, what + "; refusing it: remove it (`sudo rm " + path_of(name) +
                               "`) and find out what created it");
}

void check_regular(const std::string& name, const struct stat& st) {
  if (!S_ISREG(st.st_mode))
    refuse_squatter(name, std::string("is ") + file_type(st.st_mode) + " (" + path_of(name) +
                              "), expected a shared-memory object (a regular file)");
}

}  // namespace

std::string hex(uint64_t v) {
  char buf[19];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

uint64_t new_generation() {
  const auto splitmix64 = [](uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  uint64_t random = 0;
  if (::getrandom(&random, sizeof random, GRND_NONBLOCK) != static_cast<ssize_t>(sizeof random)) random = 0;
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  const uint64_t wall = static_cast<uint64_t>(ts.tv_sec) * 1'000'000'000ULL + static_cast<uint64_t>(ts.tv_nsec);
  const uint64_t g = splitmix64(random ^ splitmix64(wall ^ (static_cast<uint64_t>(::getpid()) << 40)));
  return g == 0 ? 1 : g;
}

std::optional<OpenedObject> open_trusted(const std::string& name, const std::string& writer_user) {
  const int fd = ::shm_open(name.c_str(), O_RDONLY | O_NONBLOCK, 0);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) return std::nullopt;
    if (err == EACCES) throw SegmentError(name, permission_hint(name));
    if (err == ELOOP) refuse_squatter(name, "is a symbolic link (" + path_of(name) + "), expected a shared-memory object");
    throw SegmentError(name, "cannot open it read-only: " + errno_text(err));
  }
  OpenedObject o{FileDescriptor(fd), 0};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw SegmentError(name, "fstat failed: " + errno_text(errno));
  check_regular(name, st);
  const uid_t self = ::geteuid();
  if (st.st_uid != 0 && st.st_uid != self) {
    const std::optional<uid_t> writer = uid_of(writer_user);
    if (!writer || *writer != st.st_uid)
      refuse_squatter(name, "is owned by " + user_text(st.st_uid) + ", expected root, this user (" + user_text(self) +
                                ")" +
                                (writer_user.empty() ? std::string()
                                 : writer ? " or its writer " + user_text(*writer)
                                          : " or its writer's user " + writer_user + " (no such user here)"));
  }
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0)
    refuse_squatter(name, "is mode " + mode_text(st.st_mode) +
                              ": writable by others than its owner, expected 0640 (its writer alone writes it)");
  o.size = static_cast<uint64_t>(st.st_size);
  return o;
}

Mapping map_read_only(const std::string& name, const OpenedObject& object, std::size_t length) {
  void* p = ::mmap(nullptr, length, PROT_READ, MAP_SHARED, object.fd.get(), 0);
  if (p == MAP_FAILED) throw SegmentError(name, "cannot map " + std::to_string(length) + " bytes read-only: " + errno_text(errno));
  return {p, length, false};
}

LockFile lock_writer(const std::string& name, const std::string& lock_dir, const char* if_held) {
  const std::string dir = lock_dir.empty() ? default_lock_dir() : lock_dir;
  const std::string path = dir + "/" + name.substr(1) + std::string(kLockSuffix);
  // A writer ending cleanly removes the file while it holds the lock (LockFile::release). One
  // that opened it just before then gets the lock on a removed file: it tries again, on a new
  // one. Twice is the most a single removal can cost; the rest is a margin.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int raw = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0600);
    if (raw < 0) {
      const int err = errno;
      if (err == ENOENT)
        throw SegmentError(name, "the writer's lock directory " + dir +
                                     " does not exist (expected the unit's RuntimeDirectory=, or a directory given "
                                     "as the lock directory)");
      if (err == ELOOP) throw SegmentError(name, "the writer's lock file " + path + " is a symbolic link; refusing it");
      throw SegmentError(name, "cannot open the writer's lock file " + path + ": " + errno_text(err) +
                                   " (expected a directory this user may write: the unit's RuntimeDirectory=)");
    }
    FileDescriptor fd(raw);
    struct stat st {};
    if (::fstat(raw, &st) != 0) throw SegmentError(name, "fstat of " + path + " failed: " + errno_text(errno));
    if (!S_ISREG(st.st_mode) || st.st_uid != ::geteuid())
      throw SegmentError(name, "the writer's lock file " + path + " is " + file_type(st.st_mode) + " owned by " +
                                   user_text(st.st_uid) + ", expected a regular file of this user (" +
                                   user_text(::geteuid()) + "); remove it");
    if (::flock(raw, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      if (err != EWOULDBLOCK) throw SegmentError(name, "flock of " + path + " failed: " + errno_text(err));
      char buf[32] = {};
      const ssize_t n = ::pread(raw, buf, sizeof buf - 1, 0);
      const long pid = n > 0 ? std::strtol(buf, nullptr, 10) : 0;
      throw SegmentError(name, "already held by a live writer (pid " + std::to_string(pid) + "), lock file " + path +
                                   "; " + if_held);
    }
    struct stat now {};
    if (::stat(path.c_str(), &now) != 0 || now.st_dev != st.st_dev || now.st_ino != st.st_ino)
      continue;  // locked a file its writer removed meanwhile
    (void)::fchmod(raw, 0600);  // ours: whatever mode it had, nobody else may open it
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(raw, 0) != 0 || ::pwrite(raw, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
      throw SegmentError(name, "cannot write the pid into the lock file " + path + ": " + errno_text(errno));
    return LockFile(std::move(fd), path);
  }
  throw SegmentError(name, "the writer's lock file " + path + " kept being removed under this writer (" + if_held + ")");
}

namespace {

// The stamped writer of an object of this user, if it still lives (pid 0 otherwise).
int64_t live_writer(int fd, const WriterStamp& stamp) {
  unsigned char h[256] = {};
  const std::size_t need = std::max({stamp.pid_offset + 8, stamp.created_offset + 8, stamp.state_offset + 4});
  if (need > sizeof h || ::pread(fd, h, need, 0) != static_cast<ssize_t>(need)) return 0;
  int64_t pid = 0, created = 0;
  uint32_t state = 0;
  std::memcpy(&pid, h + stamp.pid_offset, sizeof pid);
  std::memcpy(&created, h + stamp.created_offset, sizeof created);
  std::memcpy(&state, h + stamp.state_offset, sizeof state);
  if (state == static_cast<uint32_t>(WriterState::stopped) || pid <= 0 || pid > kMaxWriterPid) return 0;
  return alive_since(static_cast<pid_t>(pid), created) ? pid : 0;
}

}  // namespace

Mapping create_object(const std::string& name, std::size_t size, const WriterStamp& stamp) {
  // The lock is ours, so whatever has the name is a dead writer's leftover: if it is ours.
  if (const int old = ::shm_open(name.c_str(), O_RDONLY | O_NONBLOCK, 0); old >= 0) {
    const FileDescriptor fd(old);
    struct stat st {};
    if (::fstat(old, &st) != 0) throw SegmentError(name, "fstat failed: " + errno_text(errno));
    check_regular(name, st);
    if (st.st_uid != ::geteuid())
      refuse_squatter(name, "exists and is owned by " + user_text(st.st_uid) + ", not by this writer (" +
                                user_text(::geteuid()) + "): not a leftover of this writer");
    if (const int64_t pid = live_writer(old, stamp); pid != 0)
      throw SegmentError(name, "is in use by a live writer (pid " + std::to_string(pid) +
                                   ") whose lock is in another directory (started outside its unit, or with "
                                   "another $RUNTIME_DIRECTORY?); expected no other writer");
    if (::shm_unlink(name.c_str()) != 0 && errno != ENOENT)
      throw SegmentError(name, "cannot remove the dead writer's leftover: " + errno_text(errno));
  } else if (errno == ELOOP) {
    refuse_squatter(name, "is a symbolic link (" + path_of(name) + "), expected a shared-memory object");
  } else if (errno != ENOENT) {
    refuse_squatter(name, "exists and cannot be inspected (" + errno_text(errno) + ")");
  }
  const int raw = ::shm_open(name.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NONBLOCK, 0640);
  if (raw < 0) {
    const int err = errno;
    if (err == EEXIST)
      throw SegmentError(name, "was created again by another process right after the leftover was removed "
                               "(expected no other process creating it)");
    throw SegmentError(name, "cannot create it: " + errno_text(err) + " (expected permission to write /dev/shm)");
  }
  const FileDescriptor fd(raw);
  void* p = MAP_FAILED;
  if (::fchmod(raw, 0640) == 0 && ::ftruncate(raw, static_cast<off_t>(size)) == 0)
    p = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, raw, 0);
  if (p == MAP_FAILED) {
    const int err = errno;
    ::shm_unlink(name.c_str());
    throw SegmentError(name, "cannot size or map " + std::to_string(size) + " bytes: " + errno_text(err));
  }
  return {p, size, true};
}

void remove_object(const std::string& name) noexcept { ::shm_unlink(name.c_str()); }

}  // namespace detail
}  // namespace cubed::shm
