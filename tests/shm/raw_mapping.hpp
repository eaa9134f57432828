#pragma once
// A raw read-write mapping of a shared-memory object, as a crashed or foreign writer (or a test
// playing one) leaves it: the tests poke headers and counters through it.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstring>
#include <string>

namespace cubed::shm::test {

struct RawMapping {
  explicit RawMapping(const std::string& name, std::size_t size, bool create = false) : size(size) {
    fd = ::shm_open(name.c_str(), O_RDWR | (create ? O_CREAT | O_EXCL : 0), 0600);
    if (fd < 0) return;
    if (create && ::ftruncate(fd, static_cast<off_t>(size)) != 0) return;
    void* p = ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p != MAP_FAILED) mem = static_cast<unsigned char*>(p);
  }
  ~RawMapping() {
    if (mem) ::munmap(mem, size);
    if (fd >= 0) ::close(fd);
  }
  template <class T>
  void poke(std::size_t offset, T value) { std::memcpy(mem + offset, &value, sizeof value); }
  template <class T>
  T peek(std::size_t offset) const {
    T value{};
    std::memcpy(&value, mem + offset, sizeof value);
    return value;
  }
  std::size_t size;
  int fd = -1;
  unsigned char* mem = nullptr;
};

}  // namespace cubed::shm::test
