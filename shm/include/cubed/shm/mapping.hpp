#pragma once
// Move-only owners of what the segment's and the channels' readers and writers hold: a file
// descriptor, the writer's lock file and one mmap of a shared-memory object.
#include <cstddef>
#include <string>
#include <utility>

namespace cubed::shm {

class FileDescriptor {
 public:
  FileDescriptor() noexcept = default;
  explicit FileDescriptor(int fd) noexcept : fd_(fd) {}
  FileDescriptor(FileDescriptor&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  FileDescriptor& operator=(FileDescriptor&& o) noexcept {
    if (this != &o) {
      reset();
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() { reset(); }

  [[nodiscard]] int get() const noexcept { return fd_; }
  [[nodiscard]] bool valid() const noexcept { return fd_ >= 0; }
  void reset() noexcept;

 private:
  int fd_ = -1;
};

// A writer's lock file (detail::lock_writer): the descriptor holding flock(LOCK_EX), and the
// path. A clean end removes the file while the lock is still held, so stopped writers leave
// nothing behind; lock_writer checks after flock that the path still names the file it
// locked, so a writer that opened the file just before the removal retries on a new one.
class LockFile {
 public:
  LockFile() noexcept = default;
  LockFile(FileDescriptor fd, std::string path) noexcept : fd_(std::move(fd)), path_(std::move(path)) {}
  LockFile(LockFile&& o) noexcept : fd_(std::move(o.fd_)), path_(std::exchange(o.path_, {})) {}
  LockFile& operator=(LockFile&& o) noexcept {
    if (this != &o) {
      release();
      fd_ = std::move(o.fd_);
      path_ = std::exchange(o.path_, {});
    }
    return *this;
  }
  LockFile(const LockFile&) = delete;
  LockFile& operator=(const LockFile&) = delete;
  ~LockFile() { release(); }

  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  void release() noexcept;  // unlink, then close (which drops the lock)

 private:
  FileDescriptor fd_;
  std::string path_;
};

class Mapping {
 public:
  Mapping() noexcept = default;
  Mapping(void* address, std::size_t size, bool writable) noexcept
      : address_(address), size_(size), writable_(writable) {}
  Mapping(Mapping&& o) noexcept
      : address_(std::exchange(o.address_, nullptr)), size_(std::exchange(o.size_, 0)), writable_(o.writable_) {}
  Mapping& operator=(Mapping&& o) noexcept {
    if (this != &o) {
      reset();
      address_ = std::exchange(o.address_, nullptr);
      size_ = std::exchange(o.size_, 0);
      writable_ = o.writable_;
    }
    return *this;
  }
  Mapping(const Mapping&) = delete;
  Mapping& operator=(const Mapping&) = delete;
  ~Mapping() { reset(); }

  [[nodiscard]] void* address() const noexcept { return address_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool writable() const noexcept { return writable_; }
  void reset() noexcept;  // munmap

 private:
  void* address_ = nullptr;
  std::size_t size_ = 0;
  bool writable_ = false;
};

}  // namespace cubed::shm
