#pragma once
// Runs the built cubestat (CUBESTAT_BINARY, a compile definition) as a child process with
// stdout and stderr captured through pipes, or under a pseudo-terminal for --watch.
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace cubed::cubestat::test {

struct Output {
  int exit_status = -1;  // exit code, or 128 + signal if it was killed
  std::string out;
  std::string err;
};

class Child {
 public:
  explicit Child(const std::vector<std::string>& args);  // argv[0] is CUBESTAT_BINARY
  Child(const std::string& binary, const std::vector<std::string>& args);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // Reads stderr until it contains `text` or `timeout_ms` passes; true if found.
  bool wait_for_stderr(const std::string& text, int timeout_ms);
  // Reads stdout until it contains `text` (searching from byte `from`); true if found.
  bool wait_for_stdout(const std::string& text, int timeout_ms, std::size_t from = 0);
  [[nodiscard]] const std::string& stdout_so_far() const noexcept { return result_.out; }
  [[nodiscard]] const std::string& stderr_so_far() const noexcept { return result_.err; }
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  void signal(int sig) const;
  // Reads both pipes to the end and reaps the child (kills it after timeout_ms).
  Output finish(int timeout_ms = 60'000);

 private:
  void pump(int timeout_ms);
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  Output result_;
};

// Runs cubestat with `args` to completion.
Output run(const std::vector<std::string>& args, int timeout_ms = 60'000);

// Runs cubestat under a pty (forkpty) for `run_ms`, then sends `sig` and collects everything
// it wrote to the terminal until it exits.
Output run_in_pty(const std::vector<std::string>& args, int run_ms, int sig);

}  // namespace cubed::cubestat::test
