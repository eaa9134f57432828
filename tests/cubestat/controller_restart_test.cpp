// A controller killed with SIGKILL and started again, as real processes: cubestat (its controller
// view in --json, and --channels) never shows the dead controller's motor_enabled as current once
// its status is older than the monitors' late bound (shm::late_after_ns), says it is gone, and
// follows the new controller.
// The controllers are child processes publishing a ControllerStatus every 5 ms through the shm
// ChannelWriter, as cube-balancer does every cycle.
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>
#include <cubed/shm/writer_view.hpp>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

constexpr int64_t kControllerPeriodNs = 5'000'000;
// The monitors' bound (shm/writer_view.hpp): a status older than this is not current.
constexpr int64_t kLateAfterNs = shm::late_after_ns(kControllerPeriodNs);

// A controller process: publishes `mode` with the motor on or off every 5 ms until killed.
// Returns once it has published (its pid), so the channel exists.
pid_t start_controller(const std::string& name, const char* mode, bool motor_on) {
  int ready[2];
  if (::pipe(ready) != 0) return -1;
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(ready[0]);
    auto w = shm::ChannelWriter<shm::ControllerStatus>::create(name, kControllerPeriodNs);
    shm::ControllerStatus s{};
    shm::set_text(s.mode_text, mode);
    shm::set_text(s.reason_text, "none");
    s.flags = motor_on ? shm::kControllerMotorEnabled : 0U;
    s.torque_nm = motor_on ? 0.05 : 0.0;
    for (;;) {
      ++s.seq;
      s.time_ns = shm::monotonic_ns();
      w.publish(s);
      if (s.seq == 1) {
        (void)!::write(ready[1], "x", 1);
        ::close(ready[1]);
      }
      const timespec step{0, kControllerPeriodNs};
      ::nanosleep(&step, nullptr);
    }
  }
  ::close(ready[1]);
  char c = 0;
  const bool ok = child > 0 && ::read(ready[0], &c, 1) == 1;
  ::close(ready[0]);
  return ok ? child : -1;
}

void kill_and_reap(pid_t pid) {
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

std::vector<nlohmann::json> json_lines(const std::string& out) {
  std::vector<nlohmann::json> v;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) v.push_back(nlohmann::json::parse(line));
  return v;
}

const nlohmann::json* channel_row(const nlohmann::json& channels, const std::string& name) {
  for (const nlohmann::json& c : channels)
    if (c.at("name") == name) return &c;
  return nullptr;
}

struct Controllers {
  ~Controllers() {
    kill_all();
    shm::detail::remove_channel(name);
  }
  // A controller publishing `mode` on the channel, killed at the end if still running; <= 0 if
  // it did not start.
  pid_t start(const char* mode, bool motor_on) {
    const pid_t p = start_controller(name, mode, motor_on);
    if (p > 0) live.push_back(p);
    return p;
  }
  // kill -9 (and reap) each controller started and still running.
  void kill_all() {
    for (pid_t p : live) kill_and_reap(p);
    live.clear();
  }
  std::string name;
  std::vector<pid_t> live;
};

TEST(CubestatControllerRestart, AKilledControllersMotorIsNeverShownLiveAndTheRestartedOneIsFollowed) {
  const FixedSegment seg("ctrl_restart");
  Controllers ctl{seg.name + ".controller", {}};
  const pid_t first = ctl.start("balance", true);
  ASSERT_GT(first, 0);

  Child c({"--shm", seg.name, "--json", "0.1", "150"});
  ASSERT_TRUE(c.wait_for_stdout("\"mode\":\"balance\"", 10'000)) << c.stdout_so_far() << c.stderr_so_far();
  ctl.kill_all();
  const int64_t killed_ns = shm::monotonic_ns();  // its last status is older than this
  const std::size_t after_kill = c.stdout_so_far().size();
  // cubestat checks the writer's process once a second (reading its output meanwhile).
  EXPECT_TRUE(c.wait_for_stdout("\"writer\":\"gone\"", 10'000, after_kill)) << c.stdout_so_far().substr(after_kill);

  const pid_t second = ctl.start("idle", false);
  ASSERT_GT(second, 0);
  EXPECT_TRUE(c.wait_for_stdout("\"mode\":\"idle\"", 10'000, after_kill))
      << "the restarted controller was never shown:\n" << c.stdout_so_far().substr(after_kill);
  (void)c.wait_for_stdout("no such text", 300);  // a few lines more of the new controller
  c.signal(SIGTERM);
  const Output o = c.finish();

  bool shown_gone = false, shown_second = false, row_followed = false;
  for (const nlohmann::json& j : json_lines(o.out)) {
    const int64_t t = j.at("time_ns").get<int64_t>();
    const nlohmann::json& ctrl = j.at("controller");
    if (!ctrl.is_object()) continue;
    const bool motor_live = ctrl.at("motor_enabled") == true;
    if (t > killed_ns + kLateAfterNs) {
      EXPECT_FALSE(motor_live) << "the dead controller's motor shown as current, "
                               << static_cast<double>(t - killed_ns) * 1e-6 << " ms after its kill: " << ctrl.dump();
    }
    if (ctrl.value("writer_pid", int64_t{0}) == first && ctrl.value("writer", "") == "gone") {
      shown_gone = true;
      EXPECT_TRUE(ctrl.at("motor_enabled").is_null()) << ctrl.dump();
      EXPECT_EQ(ctrl.at("live"), false) << ctrl.dump();
    }
    if (ctrl.value("writer_pid", int64_t{0}) == second && ctrl.value("writer", "") == "running") {
      shown_second = true;
      EXPECT_EQ(ctrl.at("mode"), "idle");
      EXPECT_EQ(ctrl.at("motor_enabled"), false);
    }
    const nlohmann::json* row = channel_row(j.at("channels"), ctl.name);
    if (row != nullptr && row->at("writer_pid") == second && row->at("writer") == "running") row_followed = true;
  }
  EXPECT_TRUE(shown_gone) << "the killed controller was never shown as gone:\n" << o.out;
  EXPECT_TRUE(shown_second) << o.out;
  EXPECT_TRUE(row_followed) << "the channel row never showed the new writer:\n" << o.out;
}

// --channels alone (the table, every INTERVAL): the .controller row follows the restarted writer.
TEST(CubestatControllerRestart, TheChannelTableFollowsARestartedWriter) {
  const FixedSegment seg("ctrl_table");
  Controllers ctl{seg.name + ".controller", {}};
  const pid_t first = ctl.start("balance", true);
  ASSERT_GT(first, 0);
  Child c({"--shm", seg.name, "--channels", "0.1", "150"});
  const std::string first_pid = "(" + std::to_string(first) + ")";
  ASSERT_TRUE(c.wait_for_stdout(first_pid, 10'000)) << c.stdout_so_far();
  ctl.kill_all();
  const std::size_t after_kill = c.stdout_so_far().size();
  EXPECT_TRUE(c.wait_for_stdout(" gone ", 10'000, after_kill)) << c.stdout_so_far().substr(after_kill);
  const pid_t second = ctl.start("idle", false);
  ASSERT_GT(second, 0);
  const std::size_t after_restart = c.stdout_so_far().size();
  EXPECT_TRUE(c.wait_for_stdout("(" + std::to_string(second) + ")", 10'000, after_restart))
      << "the table never showed the new writer:\n" << c.stdout_so_far().substr(after_restart);
  c.signal(SIGTERM);
  const Output o = c.finish();
  const std::string tail = o.out.substr(o.out.rfind("channel "));
  EXPECT_NE(tail.find("(" + std::to_string(second) + ")"), std::string::npos) << tail;
  EXPECT_EQ(tail.find("(" + std::to_string(first) + ")"), std::string::npos) << tail;
}

// A controller killed (not restarted) before cubestat starts: one look says gone, not current.
TEST(CubestatControllerRestart, OnceOnAKilledControllerSaysGoneWithNoCurrentMotorState) {
  const FixedSegment seg("ctrl_gone");
  Controllers ctl{seg.name + ".controller", {}};
  const pid_t first = ctl.start("balance", true);
  ASSERT_GT(first, 0);
  ctl.kill_all();
  const Output o = run({"--shm", seg.name, "--once", "--json"});
  const nlohmann::json ctrl = nlohmann::json::parse(o.out).at("controller");
  ASSERT_TRUE(ctrl.is_object()) << o.out;
  EXPECT_EQ(ctrl.at("mode"), "balance") << "the last mode stays readable";
  EXPECT_EQ(ctrl.value("writer", ""), "gone") << ctrl.dump();
  EXPECT_EQ(ctrl.value("writer_pid", int64_t{0}), first) << ctrl.dump();
  EXPECT_TRUE(ctrl.at("motor_enabled").is_null()) << ctrl.dump();
  EXPECT_TRUE(ctrl.at("torque_nm").is_null()) << ctrl.dump();

  const Output text = run({"--shm", seg.name, "--once"});
  EXPECT_NE(text.out.find("controller balance (none), GONE"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("torque"), std::string::npos) << "no torque shown as current:\n" << text.out;
}

// A controller that hangs (SIGSTOP: alive, not publishing) is LATE, not gone, and its motor is
// not shown as current; once it runs again (SIGCONT) it is current again.
TEST(CubestatControllerRestart, AHungControllerIsLateWithNoCurrentMotorStateUntilItRunsAgain) {
  const FixedSegment seg("ctrl_hung");
  Controllers ctl{seg.name + ".controller", {}};
  const pid_t pid = ctl.start("balance", true);
  ASSERT_GT(pid, 0);
  ::kill(pid, SIGSTOP);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, WUNTRACED), pid);
  const timespec pause{0, 2 * kLateAfterNs};
  ::nanosleep(&pause, nullptr);
  const Output hung = run({"--shm", seg.name, "--once", "--json"});
  const nlohmann::json h = nlohmann::json::parse(hung.out).at("controller");
  ASSERT_TRUE(h.is_object()) << hung.out;
  EXPECT_EQ(h.value("writer", ""), "late") << h.dump();
  EXPECT_EQ(h.value("live", true), false) << h.dump();
  EXPECT_TRUE(h.at("motor_enabled").is_null()) << h.dump();
  EXPECT_NE(run({"--shm", seg.name, "--once"}).out.find("controller balance (none), LATE (pid " + std::to_string(pid)),
            std::string::npos);

  ::kill(pid, SIGCONT);
  nlohmann::json a = nlohmann::json::object();
  for (int i = 0; i < 20 && a.value("writer", "") != "running"; ++i) {  // a loaded machine may delay it
    ::nanosleep(&pause, nullptr);
    const nlohmann::json c = nlohmann::json::parse(run({"--shm", seg.name, "--once", "--json"}).out).at("controller");
    if (c.is_object()) a = c;
  }
  EXPECT_EQ(a.value("writer", ""), "running") << a.dump();
  EXPECT_EQ(a.at("motor_enabled"), true) << a.dump();
}

// The monitors' rule, the bridge's too: a status is current until it is 10 of its channel's
// periods old (at least 50 ms), then late while its writer lives, in the controller view and in
// the channel table alike. A 100 ms period here: the bound (1 s) is far from the time cubestat
// takes to start, and 4 periods are past the 3 cubestat once had of its own.
TEST(CubestatControllerRestart, AStatusIsCurrentForTenPeriodsThenLate) {
  const FixedSegment seg("ctrl_late");
  constexpr int64_t kPeriod = 100'000'000;
  auto w = shm::ChannelWriter<shm::ControllerStatus>::create(seg.name + ".controller", kPeriod);
  shm::ControllerStatus s{};
  shm::set_text(s.mode_text, "balance");
  shm::set_text(s.reason_text, "none");
  s.flags = shm::kControllerMotorEnabled;
  s.seq = 1;
  s.time_ns = shm::monotonic_ns() - 4 * kPeriod;
  w.publish(s);
  const nlohmann::json young = nlohmann::json::parse(run({"--shm", seg.name, "--once", "--json"}).out);
  EXPECT_EQ(young.at("controller").value("writer", ""), "running") << young.dump();
  EXPECT_EQ(young.at("controller").at("motor_enabled"), true) << young.dump();
  const nlohmann::json* row = channel_row(young.at("channels"), seg.name + ".controller");
  ASSERT_NE(row, nullptr) << young.dump();
  EXPECT_EQ(row->at("writer"), "running");

  s.seq = 2;
  s.time_ns = shm::monotonic_ns() - 20 * kPeriod;
  w.publish(s);
  const nlohmann::json old = nlohmann::json::parse(run({"--shm", seg.name, "--once", "--json"}).out);
  EXPECT_EQ(old.at("controller").value("writer", ""), "late") << old.dump();
  EXPECT_EQ(old.at("controller").value("live", true), false) << old.dump();
  EXPECT_TRUE(old.at("controller").at("motor_enabled").is_null()) << old.dump();
  row = channel_row(old.at("channels"), seg.name + ".controller");
  ASSERT_NE(row, nullptr) << old.dump();
  EXPECT_EQ(row->at("writer"), "late") << "a writer that lives and writes nothing is late in the table too";
  EXPECT_NE(run({"--shm", seg.name, "--once"}).out.find("controller balance (none), LATE (pid " + std::to_string(::getpid())),
            std::string::npos);
}

// The rule is a policy: --help states it, with the words the views print.
TEST(CubestatControllerRestart, HelpStatesTheMonitorsRule) {
  const Output o = run({"--help"});
  ASSERT_EQ(o.exit_status, 0);
  std::string text;  // the help as one line: its sentences are wrapped at 88 columns
  for (const char c : o.out)
    if (!(c == ' ' || c == '\n') || (!text.empty() && text.back() != ' ')) text += c == '\n' ? ' ' : c;
  for (const char* s : {"A status is current only while its writer runs and it is at most 10 of the channel's periods "
                        "old (at least 50 ms",
                        "(LATE: it hangs", "late (nothing new for 10 of its periods, at least 50 ms, its process alive"})
    EXPECT_NE(text.find(s), std::string::npos) << s;
}

}  // namespace
}  // namespace cubed::cubestat::test
