// What the tests that run the real binaries (cubed, cube-balancer) share: where the sources
// and the test's work directory are, a child started and waited for, a log's tail for a
// failure message, and config/sim.toml with one line changed.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "files.hpp"

namespace cubed::test {

inline std::string source_dir() { return std::getenv("CUBED_SOURCE_DIR"); }
inline std::string work_dir() { return std::string(std::getenv("CUBED_BINARY_DIR")) + "/tests/balancer"; }

// fork + exec of argv[0] (a path) with stdout/stderr to `log`; returns the pid. The log is
// emptied before the fork, so what the caller reads from it is this child's, never a previous
// run's that the child has not yet truncated.
inline pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  std::ofstream(log, std::ios::trunc).close();
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(log.c_str(), "a", stdout);
    std::freopen(log.c_str(), "a", stderr);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

// Exit status (128 + signal if killed by one).
inline int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The same, or -1 if it had to be killed after `seconds` (it hung).
inline int wait_exit_within(pid_t pid, int seconds) {
  for (int i = 0; i < seconds * 100; ++i) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return -1;
}

inline std::string tail(const std::string& path, std::size_t max = 2000) {
  const std::string text = slurp(path);
  return text.size() > max ? text.substr(text.size() - max) : text;
}

// config/sim.toml with the first line that starts with `key =` replaced by `line`, written to
// the work directory as `file`; its path.
inline std::string sim_config_with(const std::string& key, const std::string& line, const std::string& file) {
  std::ifstream in(source_dir() + "/config/sim.toml");
  std::stringstream out;
  bool replaced = false;
  for (std::string l; std::getline(in, l);) {
    if (!replaced && l.rfind(key + " =", 0) == 0) {
      l = line;
      replaced = true;
    }
    out << l << '\n';
  }
  EXPECT_TRUE(replaced) << "config/sim.toml has no " << key << " line";
  const std::string path = work_dir() + "/" + file;
  std::ofstream(path) << out.str();
  return path;
}

}  // namespace cubed::test
