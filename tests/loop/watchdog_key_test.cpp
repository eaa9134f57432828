// [service] watchdog does what cubed.toml says: with true, the real cubed (on config/sim.toml)
// sends systemd WATCHDOG=1 while it publishes; with false, never, even though systemd asks
// (WATCHDOG_USEC set), and it says so in its log. The test plays systemd: a datagram socket
// named by NOTIFY_SOCKET that collects what cubed sends, READY=1 and STOPPING=1 included (they
// show the socket was heard in both runs).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"
#include "config_copy.hpp"

namespace cubed::test {
namespace {

struct Notified {
  int status = -1;
  std::vector<std::string> messages;
  std::string log;
};

int count(const std::vector<std::string>& messages, const std::string& line) {
  int n = 0;
  for (const std::string& m : messages) n += (m == line || m.rfind(line + "\n", 0) == 0) ? 1 : 0;
  return n;
}

// cubed for 1.5 s (300 cycles) with systemd's WatchdogSec=0.2s: a pet every 100 ms.
Notified run_cubed(const std::string& watchdog) {
  const std::string label = "watchdog_" + watchdog;
  const std::string socket_path = "/tmp/cubed_" + label + "." + std::to_string(::getpid()) + ".sock";
  const std::string config = write_sim_config_copy(
      {{"watchdog", watchdog}, {"name", "\"/cubed." + label + "." + std::to_string(::getpid()) + "\""}},
      binary_dir() + "/loop_" + label + ".toml");
  const std::string log = binary_dir() + "/loop_" + label + ".log";
  Notified out;
  ::unlink(socket_path.c_str());
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", socket_path.c_str());
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ADD_FAILURE() << "cannot bind " << socket_path;
    return out;
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("NOTIFY_SOCKET", socket_path.c_str(), 1);
    ::setenv("WATCHDOG_USEC", "200000", 1);
    ::unsetenv("WATCHDOG_PID");
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(log_fd, 1);
    ::dup2(log_fd, 2);
    ::execl(CUBED_EXE, CUBED_EXE, "--config", config.c_str(), "--allow-non-rt", "--cycles", "300",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  char buf[512];
  const auto drain = [&] {
    for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) out.messages.emplace_back(buf, static_cast<size_t>(n));
  };
  for (int raw = 0;;) {
    drain();
    const pid_t done = ::waitpid(pid, &raw, WNOHANG);
    if (done == pid) {
      out.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  drain();
  ::close(fd);
  ::unlink(socket_path.c_str());
  out.log = read_text(log);
  return out;
}

TEST(WatchdogKey, TruePetsSystemdWhileTheLoopPublishes) {
  const Notified n = run_cubed("true");
  ASSERT_EQ(n.status, 0) << n.log;
  EXPECT_EQ(count(n.messages, "READY=1"), 1) << "the socket was heard";
  EXPECT_EQ(count(n.messages, "STOPPING=1"), 1);
  // 1.5 s of publishing at a pet per 100 ms; a loaded machine may lose a few.
  EXPECT_GE(count(n.messages, "WATCHDOG=1"), 5);
  EXPECT_EQ(n.log.find("watchdog = false"), std::string::npos) << n.log;
}

TEST(WatchdogKey, FalseNeverPetsThoughSystemdAsksAndSaysSo) {
  const Notified n = run_cubed("false");
  ASSERT_EQ(n.status, 0) << n.log;
  EXPECT_EQ(count(n.messages, "READY=1"), 1) << "the socket was heard";
  EXPECT_EQ(count(n.messages, "STOPPING=1"), 1);
  EXPECT_EQ(count(n.messages, "WATCHDOG=1"), 0);
  EXPECT_NE(n.log.find("[service] watchdog = false: no WATCHDOG=1, although systemd asks for one every 200 ms"),
            std::string::npos)
      << n.log;
}

}  // namespace
}  // namespace cubed::test
