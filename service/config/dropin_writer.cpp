#include "config/dropin_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "config/config_layers.hpp"

namespace cubed::config {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  std::string message = path + ": " + what + ": " + std::strerror(error);
  if (error == EACCES || error == EPERM || error == EROFS)
    message += " (the service's configuration belongs to root: run with sudo, or write elsewhere with --out FILE)";
  throw std::runtime_error(message);
}

std::string parent_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Writes all of text to fd: 0, or the errno of the failure.
int write_all(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string dir = parent_of(path);
  std::string temp = dir + "/." + base_of(path) + ".XXXXXX";
  std::vector<char> name(temp.begin(), temp.end());
  name.push_back('\0');
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) fail(path, "cannot create a temporary file in " + dir, errno);
  temp = name.data();
  const auto abandon = [&](const char* what) {
    const int error = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    fail(path, std::string(what) + " " + temp, error);
  };
  if (::fchmod(fd, 0644) != 0) abandon("cannot set the mode of");
  if (const int error = write_all(fd, text); error != 0) {
    errno = error;
    abandon("cannot write");
  }
  if (::fsync(fd) != 0) abandon("cannot sync");
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    fail(path, "cannot close " + temp, error);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp.c_str());
    fail(path, "cannot rename the temporary file into place", error);
  }
  // The rename itself survives a power cut once the directory is synced.
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    (void)::fsync(dir_fd);
    ::close(dir_fd);
  }
}

void write_output_file(const std::string& path, const std::string& text) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) {
    write_file_atomically(path, text);
    return;
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open for writing", errno);
  const int error = write_all(fd, text);
  ::close(fd);
  if (error != 0) fail(path, "cannot write", error);
}

std::string write_dropin(const std::string& main_path, const std::string& name, const std::string& text) {
  const std::string dir = dropin_directory(main_path);
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) fail(dir, "cannot create the drop-in directory", errno);
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) fail(dir, "cannot stat the drop-in directory", errno);
  if (!S_ISDIR(st.st_mode)) fail(dir, "expected a directory of drop-in *.toml files", ENOTDIR);
  const std::string path = dir + "/" + name;
  write_file_atomically(path, text);
  return path;
}

}  // namespace cubed::config
