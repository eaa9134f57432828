// cubestat --channels (and the channel section of --watch): every channel beside the state
// with its writer, rate and age, on channels the test writes itself — one published at a
// known rate, one written once and then left, one whose writer is killed, one absent.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/motor_messages.hpp>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

// Publishes a MotorCommand every 10 ms (100 Hz) until destroyed.
struct CommandAt100Hz {
  explicit CommandAt100Hz(const std::string& name)
      : writer(shm::ChannelWriter<shm::MotorCommand>::create(name, 10'000'000)), thread([this] { run(); }) {}
  ~CommandAt100Hz() {
    stop = true;
    thread.join();
  }
  void run() {
    uint64_t seq = 0;
    auto next = std::chrono::steady_clock::now();
    while (!stop) {
      shm::MotorCommand c{};
      c.seq = ++seq;
      c.time_ns = shm::monotonic_ns();
      writer.publish(c);
      next += std::chrono::milliseconds(10);
      std::this_thread::sleep_until(next);
    }
  }
  shm::ChannelWriter<shm::MotorCommand> writer;
  std::atomic<bool> stop{false};
  std::thread thread;
};

const nlohmann::json& row(const nlohmann::json& channels, const std::string& name) {
  for (const nlohmann::json& c : channels)
    if (c.at("name") == name) return c;
  throw std::runtime_error("no row for " + name);
}

TEST(CubestatChannels, ShowsEachChannelsWriterRateAndAge) {
  const FixedSegment seg("channels");
  const CommandAt100Hz command(seg.name + ".command");
  auto controller = shm::ChannelWriter<shm::ControllerStatus>::create(seg.name + ".controller", 5'000'000);
  shm::ControllerStatus status{};
  status.seq = 1;
  status.time_ns = shm::monotonic_ns();
  controller.publish(status);  // once: a writer that runs but has stopped publishing
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  const Output o = run({"--shm", seg.name, "--channels", "--once", "--json", "--poll", "0.5"});
  EXPECT_EQ(o.exit_status, 1) << "the controller's writer is late: " << o.out << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  const nlohmann::json& ch = j.at("channels");
  ASSERT_EQ(ch.size(), 4U) << o.out;

  const nlohmann::json& state = row(ch, seg.name);
  EXPECT_EQ(state.at("kind"), "state");
  EXPECT_EQ(state.at("writer"), "running");
  EXPECT_EQ(state.at("writer_pid"), ::getpid());

  const nlohmann::json cmd = row(ch, seg.name + ".command");  // a copy: the name is a temporary
  EXPECT_EQ(cmd.at("kind"), "MOTORCMD");
  EXPECT_EQ(cmd.at("writer"), "running");
  EXPECT_EQ(cmd.at("writer_pid"), ::getpid());
  // 100 Hz over 0.5 s; the bounds allow a loaded 2-core machine's sleeps.
  ASSERT_TRUE(cmd.at("rate_hz").is_number()) << o.out;
  EXPECT_GT(cmd.at("rate_hz").get<double>(), 40.0);
  EXPECT_LT(cmd.at("rate_hz").get<double>(), 130.0);
  EXPECT_LT(cmd.at("age_ns").get<int64_t>(), 500'000'000);

  const nlohmann::json ctrl = row(ch, seg.name + ".controller");
  EXPECT_EQ(ctrl.at("kind"), "CTRLSTAT");
  EXPECT_EQ(ctrl.at("writer"), "late") << "alive, nothing new for more than 10 periods";
  EXPECT_EQ(ctrl.at("messages"), 1);
  EXPECT_EQ(ctrl.at("rate_hz").get<double>(), 0.0) << "written once, 0.8 s ago";
  EXPECT_GT(ctrl.at("age_ns").get<int64_t>(), 700'000'000);

  const nlohmann::json motor = row(ch, seg.name + ".motor");
  EXPECT_EQ(motor.at("present"), false);
  EXPECT_EQ(motor.at("writer"), "absent");
  EXPECT_TRUE(motor.at("rate_hz").is_null());
}

TEST(CubestatChannels, TheTableFits80ColumnsAndNamesAnAbsentChannel) {
  const FixedSegment seg("chtable");
  const CommandAt100Hz command(seg.name + ".command");
  const Output o = run({"--shm", seg.name, "--channels", "--once"});
  ASSERT_EQ(o.exit_status, 0) << o.err;
  std::istringstream lines(o.out);
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) EXPECT_LE(line.size(), 80U) << line;
  EXPECT_EQ(n, 5) << "a header and four channels:\n" << o.out;
  EXPECT_TRUE(std::regex_search(o.out, std::regex(R"(\.command +MOTORCMD +\S+ \(\d+\) +running +\d+\.\d +\d+\.\d)")))
      << o.out;
  EXPECT_TRUE(std::regex_search(o.out, std::regex(R"(\.motor +MOTORREP +- +absent +- +-)"))) << o.out;
}

// A motor report written by a user nobody trusts (as when the operator runs the balancer as
// themselves): shown as REFUSED with its owner, and the reason under the table.
TEST(CubestatChannels, AChannelOfAnUntrustedUserIsRefusedAndItsOwnerNamed) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root: the test gives the channel to another uid";
  const FixedSegment seg("chuntrusted");
  auto motor = shm::ChannelWriter<shm::MotorReport>::create(seg.name + ".motor", 5'000'000);
  constexpr uid_t kStranger = 61999;  // no such user: an operator's own uid, say
  ASSERT_EQ(::chown(("/dev/shm" + seg.name + ".motor").c_str(), kStranger, kStranger), 0);
  const Output o = run({"--shm", seg.name, "--channels", "--once"});
  EXPECT_EQ(o.exit_status, 1) << o.out << o.err;
  EXPECT_TRUE(std::regex_search(o.out, std::regex(R"(\.motor +MOTORREP +61999 +REFUSED +- +-)"))) << o.out;
  EXPECT_NE(o.out.find("refused: "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("is owned by uid 61999"), std::string::npos) << o.out;
  const Output j = run({"--shm", seg.name, "--channels", "--once", "--json"});
  const auto channels = nlohmann::json::parse(j.out).at("channels");
  bool seen = false;
  for (const auto& c : channels) {
    if (c.at("name") != seg.name + ".motor") continue;
    seen = true;
    EXPECT_EQ(c.at("writer"), "refused");
    EXPECT_NE(c.at("refused").get<std::string>().find("61999"), std::string::npos) << c.dump();
  }
  EXPECT_TRUE(seen) << j.out;
}

TEST(CubestatChannels, AKilledWritersChannelIsGoneAndUnhealthy) {
  const FixedSegment seg("chgone");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // a controller that publishes once and is then killed: no clean-up
    auto w = shm::ChannelWriter<shm::ControllerStatus>::create(seg.name + ".controller", 5'000'000);
    shm::ControllerStatus s{};
    s.seq = 1;
    s.time_ns = shm::monotonic_ns();
    w.publish(s);
    (void)::write(ready[1], "x", 1);
    ::pause();
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  const Output o = run({"--shm", seg.name, "--channels", "--once", "--json"});
  EXPECT_EQ(o.exit_status, 1) << "a channel whose writer died is not healthy: " << o.out;
  const nlohmann::json ctrl = row(nlohmann::json::parse(o.out).at("channels"), seg.name + ".controller");
  EXPECT_EQ(ctrl.at("writer"), "gone");
  EXPECT_EQ(ctrl.at("writer_pid"), child);
  ::close(ready[0]);
  ::close(ready[1]);
  shm::detail::remove_channel(seg.name + ".controller");
}

// --watch on a 100-column terminal: 80 columns unless --wide, and the channel table in it.
std::string last_frame(const std::string& out) {
  const std::size_t home = out.rfind("\x1b[H", out.rfind("\x1b[H") - 1);
  std::string f = out.substr(home, out.rfind("\x1b[H") - home);
  return std::regex_replace(f, std::regex("\x1b\\[[0-9;?]*[A-Za-z]"), "");
}

std::size_t longest_line(const std::string& frame) {
  std::size_t longest = 0;
  std::istringstream lines(frame);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();  // the pty's newline translation
    if (line.find("phi over the last") == std::string::npos && line.find_first_of("\xe2") != std::string::npos)
      continue;  // the sparkline: multibyte block characters, one column each
    longest = std::max(longest, line.size());
  }
  return longest;
}

TEST(CubestatChannels, WatchFits80ColumnsUnlessWideAndListsTheChannels) {
  const FixedSegment seg("chwatch");
  const Output narrow = run_in_pty({"--shm", seg.name, "--watch"}, 800, SIGINT);
  const std::string f = last_frame(narrow.out);
  EXPECT_LE(longest_line(f), 80U) << f;
  EXPECT_NE(f.find("MOTORCMD"), std::string::npos) << f;
  EXPECT_NE(f.find("p99 start"), std::string::npos) << f;
  const Output wide = run_in_pty({"--shm", seg.name, "--watch", "--wide"}, 800, SIGINT);
  const std::string w = last_frame(wide.out);
  EXPECT_GT(longest_line(w), 80U) << "--wide uses the terminal's 100 columns:\n" << w;
  EXPECT_NE(w.find("p999"), std::string::npos) << w;
}

}  // namespace
}  // namespace cubed::cubestat::test
