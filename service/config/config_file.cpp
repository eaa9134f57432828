#include "config/config_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "config/config_error.hpp"

namespace cubed::config {
namespace {

const char* kind_of(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ConfigError(path, {}, {}, {}, what);
}

}  // namespace

std::string read_config_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    fail(path, std::string("cannot open the configuration file: ") + std::strerror(errno) + " (expected a TOML file)");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(path, std::string("cannot stat the configuration file: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    fail(path, std::string("the configuration is ") + kind_of(st.st_mode) + ", expected a regular TOML file");
  if (static_cast<uint64_t>(st.st_size) > kMaxConfigBytes)
    fail(path, "the configuration file is " + std::to_string(st.st_size) + " bytes, expected at most " +
                   std::to_string(kMaxConfigBytes) + " (1 MiB)");
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(path, std::string("cannot read the configuration file: ") + std::strerror(errno));
    if (n == 0) break;  // shrank meanwhile: parse what there is
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return text;
}

}  // namespace cubed::config
