// The real `cubed` started the way systemd starts it from the shipped unit: as a user that is
// not root, with exactly the unit's capabilities (AmbientCapabilities=, CapabilityBoundingSet=,
// NoNewPrivileges=, UMask=, CPUScheduling*= if it had any), read from systemd/cubed.service.in,
// on the shipped config/cubed.toml with only the bus and the data-ready swapped for the fakes,
// and its segment name set by a drop-in in cubed.toml.d/ (which the service's user must read).
// It must start and publish at SCHED_FIFO on its loop thread alone, make its segment 0640 in
// its group, be readable by a member of that group and refused (exit 2) for anyone else; the
// latency knob it cannot open is a warning, and the shipped udev rule gives it that knob.
//
// The service's user and group are numeric ids no account uses (the kernel needs no passwd
// entry), so the test creates no accounts; it needs root to switch to them (setpriv).
#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include <cubed/shm/clock.hpp>
#include <cubed/shm/layout.hpp>
#include <cubed/shm/reader.hpp>

#include "command.hpp"
#include "config_copy.hpp"

namespace cubed::test {
namespace {

namespace fs = std::filesystem;

// The unit's settings that decide what the process may do: key -> values (space-separated,
// repeated keys appended, as systemd reads lists).
std::map<std::string, std::vector<std::string>> read_unit(const std::string& path) {
  std::map<std::string, std::vector<std::string>> unit;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == '[') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::istringstream values(line.substr(eq + 1));
    for (std::string v; values >> v;) unit[line.substr(0, eq)].push_back(v);
  }
  return unit;
}

// "CAP_SYS_NICE CAP_IPC_LOCK" -> "-all,+sys_nice,+ipc_lock" (setpriv's form).
std::string setpriv_caps(const std::vector<std::string>& caps) {
  std::string out = "-all";
  for (std::string c : caps) {
    for (char& ch : c) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    out += ",+" + c.substr(c.rfind("cap_", 0) == 0 ? 4 : 0);
  }
  return out;
}

// Three consecutive ids that no user and no group has.
uid_t free_ids() {
  for (uid_t id = 61100; id < 62000; id += 3) {
    bool free = true;
    for (uid_t k = id; k < id + 3; ++k) free = free && getpwuid(k) == nullptr && getgrgid(k) == nullptr;
    if (free) return id;
  }
  return 0;
}

struct ThreadInfo {
  pid_t tid = 0;
  std::string comm;
  int policy = -1;  // 0 SCHED_OTHER, 1 SCHED_FIFO (/proc/PID/task/TID/stat field 41)
  int rt_priority = 0;
};

std::vector<ThreadInfo> threads_of(pid_t pid) {
  std::vector<ThreadInfo> out;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    ThreadInfo t;
    t.tid = static_cast<pid_t>(std::stol(task.path().filename()));
    t.comm = read_text(task.path() / "comm");
    if (!t.comm.empty() && t.comm.back() == '\n') t.comm.pop_back();
    const std::string stat = read_text(task.path() / "stat");
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // field 3 onwards
    std::vector<std::string> f;
    for (std::string x; fields >> x;) f.push_back(x);
    if (f.size() > 38) {
      t.rt_priority = std::stoi(f[37]);  // field 40
      t.policy = std::stoi(f[38]);       // field 41
    }
    out.push_back(t);
  }
  return out;
}

class RunAsUnit : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "needs root: the test switches to the unit's (numeric) user with setpriv";
    if (run_command("command -v setpriv").status != 0) GTEST_SKIP() << "setpriv (util-linux) is not installed";
    if (sysconf(_SC_NPROCESSORS_ONLN) < 2) GTEST_SKIP() << "the shipped config pins the loop to CPU 1";
    base_id_ = free_ids();
    ASSERT_NE(base_id_, 0u) << "no free numeric ids in 61100..62000";
    unit_ = read_unit(source_dir() + "/systemd/cubed.service.in");
    // Outside the checkout: a checkout in a directory other users cannot enter (root's home,
    // mode 0700) would keep the unit's user from cubed and its config. What that user runs is
    // copied here: cubed with its simulated-hardware plug-in (looked for beside the executable)
    // and cubestat.
    dir_ = (fs::temp_directory_path() / ("cubed.run_as_unit." + std::to_string(getpid()))).string();
    fs::remove_all(dir_);
    const fs::perms world_readable = fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                     fs::perms::others_read | fs::perms::others_exec;
    fs::create_directories(dir_ + "/bin");
    fs::permissions(dir_, world_readable);
    fs::permissions(dir_ + "/bin", world_readable);
    const fs::path cubed_exe(CUBED_EXE);
    for (const fs::path& file : {cubed_exe, cubed_exe.parent_path() / "cubed-sim-hardware.so", fs::path(CUBESTAT_EXE)}) {
      ASSERT_TRUE(fs::exists(file)) << file;
      fs::copy_file(file, dir_ + "/bin/" + file.filename().string(), fs::copy_options::overwrite_existing);
      fs::permissions(dir_ + "/bin/" + file.filename().string(), world_readable);
    }
    cubed_ = dir_ + "/bin/" + cubed_exe.filename().string();
    cubestat_ = dir_ + "/bin/" + fs::path(CUBESTAT_EXE).filename().string();
    // RuntimeDirectory=, as systemd makes it: owned by the service's user, the unit's mode, and
    // named to the service by $RUNTIME_DIRECTORY (where cubed keeps its writer lock).
    ASSERT_TRUE(unit_.count("RuntimeDirectory")) << "the unit gives cubed no directory for its lock";
    run_dir_ = dir_ + "/run/" + unit_["RuntimeDirectory"].front();
    fs::create_directories(run_dir_);
    ASSERT_EQ(::chown(run_dir_.c_str(), service_id(), service_id()), 0);
    const std::string run_mode = unit_.count("RuntimeDirectoryMode") ? unit_["RuntimeDirectoryMode"].front() : "0755";
    ASSERT_EQ(::chmod(run_dir_.c_str(), static_cast<mode_t>(std::stoul(run_mode, nullptr, 8))), 0);
    name_ = "/cubed.unit." + std::to_string(getpid());
    // The shipped cube's config, the bus and the data-ready swapped for the fakes. The segment
    // name of the test's own comes from a drop-in, root's file in a root-owned cubed.toml.d/ as
    // in /etc/cubed: the service publishes under it only if its user read the drop-in.
    config_ = write_config_copy("config/cubed.toml",
                                {{"bus.kind", "\"fake\""}, {"data_ready.kind", "\"timer\""},
                                 {"shm.name", "\"" + name_ + ".main\""}},
                                dir_ + "/cubed.toml", {"data_ready.chip", "data_ready.line"});
    const std::string dropins = config_ + ".d";
    fs::create_directories(dropins);
    fs::permissions(dropins, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                 fs::perms::others_read | fs::perms::others_exec);
    std::ofstream(dropins + "/50-test.toml") << "[shm]\n# The test's own segment.\nname = \"" << name_ << "\"\n";
    fs::permissions(dropins + "/50-test.toml",
                    fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
  }

  void TearDown() override {
    stop_service();
    if (!dir_.empty()) fs::remove_all(dir_);
    if (!name_.empty()) {
      for (const char* suffix : {".main", ".main.motor", ".main.command"}) fs::remove("/dev/shm" + name_ + suffix);
      fs::remove("/dev/shm" + name_);
      fs::remove("/dev/shm" + name_ + ".motor");
      fs::remove("/dev/shm" + name_ + ".command");
    }
  }

  uid_t service_id() const { return base_id_; }       // user and group of the service
  uid_t member_id() const { return base_id_ + 1; }     // a user in the service's group
  uid_t outsider_id() const { return base_id_ + 2; }   // a user in no group of it

  // The unit's ExecStart= as systemd would run it: `prefix` goes in front of cubed (e.g. chrt).
  std::string unit_command(const std::string& prefix = "") const {
    const auto get = [this](const char* key) {
      const auto it = unit_.find(key);
      return it == unit_.end() ? std::vector<std::string>{} : it->second;
    };
    std::string cmd = "umask " + (get("UMask").empty() ? std::string("0022") : get("UMask").front()) +
                      "; export RUNTIME_DIRECTORY=" + run_dir_ + "; exec ";
    if (!get("CPUSchedulingPolicy").empty()) {
      const std::string prio = get("CPUSchedulingPriority").empty() ? "1" : get("CPUSchedulingPriority").front();
      cmd += "chrt --" + get("CPUSchedulingPolicy").front() + " " + prio + " ";
    }
    cmd += "setpriv --reuid=" + std::to_string(service_id()) + " --regid=" + std::to_string(service_id()) +
           " --clear-groups";
    if (!get("AmbientCapabilities").empty()) {
      const std::string caps = setpriv_caps(get("AmbientCapabilities"));
      cmd += " --inh-caps=" + caps + " --ambient-caps=" + caps;
    }
    if (!get("CapabilityBoundingSet").empty()) cmd += " --bounding-set=" + setpriv_caps(get("CapabilityBoundingSet"));
    if (!get("NoNewPrivileges").empty() && get("NoNewPrivileges").front() == "yes") cmd += " --no-new-privs";
    // LimitRTPRIO= / LimitMEMLOCK= raise limits this sandbox may not raise (no CAP_SYS_RESOURCE);
    // the unit's CAP_SYS_NICE and CAP_IPC_LOCK make cubed independent of both, so the lower
    // limits here are only stricter than the unit.
    return cmd + " -- " + prefix + cubed_ + " --config " + config_;
  }

  void start_service(const std::string& prefix = "") {
    log_ = dir_ + "/cubed.log";
    const std::string cmd = unit_command(prefix);
    std::printf("as the unit: %s\n", cmd.c_str());
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }

  // Waits for the segment to show `samples` published samples; returns the reader.
  std::optional<shm::SegmentReader> wait_published(uint64_t samples) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      try {
        shm::SegmentReader r = shm::SegmentReader::open(name_, std::to_string(service_id()));
        shm::State s{};
        if (r.read_state(s) == shm::ReadResult::ok && s.sample_seq >= samples) return r;
      } catch (const std::exception&) {
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        ADD_FAILURE() << "cubed exited before publishing:\n" << read_text(log_);
        return std::nullopt;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "no " << samples << " samples in 20 s:\n" << read_text(log_);
    return std::nullopt;
  }

  // SIGTERM, then the exit status (or -1 if it had to be killed).
  int stop_service() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 500 && waitpid(pid_, &status, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = -1;
      return -1;
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  CommandRun cubestat_as(uid_t uid, bool in_service_group) const {
    const std::string id = std::to_string(uid);
    return run_command("setpriv --reuid=" + id + " --regid=" + id +
                       (in_service_group ? " --groups=" + std::to_string(service_id()) : std::string(" --clear-groups")) +
                       " -- " + cubestat_ + " --shm " + name_ + " --writer " + std::to_string(service_id()) +
                       " --once --json");
  }

  std::map<std::string, std::vector<std::string>> unit_;
  uid_t base_id_ = 0;
  std::string dir_, run_dir_, name_, config_, log_, cubed_, cubestat_;
  pid_t pid_ = -1;
};

TEST_F(RunAsUnit, StartsPublishesAndGuardsItsSegmentWithOnlyTheLoopAtSchedFifo) {
  ASSERT_TRUE(unit_.count("AmbientCapabilities")) << "the unit grants no capabilities?";
  EXPECT_FALSE(unit_.count("CPUSchedulingPolicy")) << "it would make every thread FIFO from exec";
  start_service();
  std::optional<shm::SegmentReader> reader = wait_published(200);
  ASSERT_TRUE(reader.has_value());
  const std::string log = read_text(log_);

  // Real time with the unit's capabilities alone; the latency knob is only a warning.
  EXPECT_NE(log.find("SCHED_FIFO priority 80 ok"), std::string::npos) << log;
  EXPECT_NE(log.find("mlockall ok"), std::string::npos) << log;
  EXPECT_NE(log.find("warning: hold /dev/cpu_dma_latency at 0 us: Permission denied"), std::string::npos) << log;
  EXPECT_EQ(reader->header().flags & shm::kRtDegraded, 0u);
  EXPECT_NE(reader->header().flags & shm::kIdleStatesAllowed, 0u) << "the missing knob is flagged for readers";
  EXPECT_NE(log.find("transfer plan per_transaction"), std::string::npos) << "the fake stands behind a Pi 4:\n" << log;

  // The segment: the service's user and group, mode 0640, whatever the umask.
  struct stat st {};
  ASSERT_EQ(::stat(("/dev/shm" + name_).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(st.st_uid, service_id());
  EXPECT_EQ(st.st_gid, service_id());
  // Its writer lock in RuntimeDirectory=, 0600: no reader can open it, so none can hold it.
  struct stat lock {};
  ASSERT_EQ(::stat((run_dir_ + name_ + ".lock").c_str(), &lock), 0) << "no lock file in " << run_dir_;
  EXPECT_EQ(lock.st_mode & 07777, 0600u);
  EXPECT_EQ(lock.st_uid, service_id());
  EXPECT_EQ(read_text(run_dir_ + name_ + ".lock"), std::to_string(pid_) + "\n") << "the writer's pid";

  // Readable by a member of the group (exit 0 healthy or 1 not valid: the shipped file is not
  // calibrated for the simulated chips), refused for anyone else.
  const CommandRun member = cubestat_as(member_id(), true);
  EXPECT_NE(member.status, 2) << member.output;
  const auto json = nlohmann::json::parse(member.output.substr(member.output.find('{')), nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << member.output;
  EXPECT_GT(json.at("seq").get<uint64_t>(), 0u);
  EXPECT_EQ(json.at("bus").at("transfer_plan"), "per_transaction");
  const CommandRun outsider = cubestat_as(outsider_id(), false);
  EXPECT_EQ(outsider.status, 2) << outsider.output;
  EXPECT_NE(outsider.output.find("Permission denied: it is mode 0640, group " + std::to_string(service_id()) +
                                 ", and this user is not in that group; add it (`sudo usermod -aG"),
            std::string::npos)
      << outsider.output;

  // Only the loop's thread (the main thread) is SCHED_FIFO; every helper is SCHED_OTHER.
  const std::vector<ThreadInfo> threads = threads_of(pid_);
  ASSERT_GE(threads.size(), 3u);
  int fifo = 0;
  for (const ThreadInfo& t : threads) {
    std::printf("thread %d %-14s policy %d rt_priority %d\n", t.tid, t.comm.c_str(), t.policy, t.rt_priority);
    if (t.tid == pid_) {
      EXPECT_EQ(t.policy, SCHED_FIFO) << "the loop";
      EXPECT_EQ(t.rt_priority, 80) << "[service] priority";
    } else {
      EXPECT_EQ(t.policy, SCHED_OTHER) << t.comm;
    }
    fifo += t.policy == SCHED_FIFO;
  }
  EXPECT_EQ(fifo, 1);

  // SIGTERM ends the loop within one period (it lands in the data-ready wait), exit 0.
  EXPECT_EQ(stop_service(), 0);
  const std::string final_log = read_text(log_);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(final_log, m, std::regex("the loop ended (\\d+) us after the stop signal")))
      << final_log;
  std::printf("SIGTERM: the loop ended %s us after the signal\n", m[1].str().c_str());
  EXPECT_LT(std::stol(m[1]), 5'000) << "one period";
}

TEST_F(RunAsUnit, HelpersStaySchedOtherWhenTheWholeProcessStartsFifo) {
  // What the earlier unit did (CPUSchedulingPolicy=fifo, priority 80): every thread inherits it.
  if (const char* emulator = std::getenv("CUBED_TEST_EMULATOR"); emulator != nullptr && *emulator != '\0') {
    GTEST_SKIP() << "under " << emulator << ": qemu-user starts a thread of its own (RCU) before cubed's main, "
                 << "so it keeps chrt's SCHED_FIFO and cubed cannot reach it; on the Pi there is no such thread";
  }
  start_service("chrt --fifo 80 ");
  ASSERT_TRUE(wait_published(50).has_value());
  int helpers = 0;
  for (const ThreadInfo& t : threads_of(pid_)) {
    if (t.tid == pid_) continue;
    ++helpers;
    EXPECT_EQ(t.policy, SCHED_OTHER) << t.comm << " kept the inherited policy";
  }
  EXPECT_GE(helpers, 3) << "log drain, watchdog, followers";
}

// What the shipped udev rule does to /dev/cpu_dma_latency, applied by hand (udev does not run
// in CI), restored afterwards.
class UdevRuleApplied {
 public:
  UdevRuleApplied(const std::string& rules_file, uid_t service_user) {
    const std::string rules = read_text(rules_file);
    std::smatch m;
    if (!std::regex_search(rules, m, std::regex("KERNEL==\"cpu_dma_latency\", OWNER=\"(\\w+)\", MODE=\"(0[0-7]{3})\"")))
      return;
    owner_ = m[1];
    mode_ = static_cast<mode_t>(std::stoul(m[2], nullptr, 8));
    if (::stat(kPath, &before_) != 0) return;
    applied_ = ::chown(kPath, service_user, before_.st_gid) == 0 && ::chmod(kPath, mode_) == 0;
  }
  ~UdevRuleApplied() {
    if (applied_) {
      (void)::chown(kPath, before_.st_uid, before_.st_gid);
      (void)::chmod(kPath, before_.st_mode & 07777);
    }
  }
  bool applied() const { return applied_; }
  const std::string& owner() const { return owner_; }
  mode_t mode() const { return mode_; }

 private:
  static constexpr const char* kPath = "/dev/cpu_dma_latency";
  struct stat before_ {};
  std::string owner_;
  mode_t mode_ = 0;
  bool applied_ = false;
};

TEST_F(RunAsUnit, TheShippedUdevRuleGivesTheServiceItsLatencyKnob) {
  if (access("/dev/cpu_dma_latency", F_OK) != 0) GTEST_SKIP() << "this kernel has no /dev/cpu_dma_latency";
  const UdevRuleApplied rule(source_dir() + "/systemd/60-cubed.rules", service_id());
  ASSERT_EQ(rule.owner(), "cubed") << "the rule names the service's user (not its group: every reader is in it)";
  EXPECT_EQ(rule.mode(), 0600u);
  ASSERT_TRUE(rule.applied());
  start_service();
  std::optional<shm::SegmentReader> reader = wait_published(20);
  ASSERT_TRUE(reader.has_value());
  const std::string log = read_text(log_);
  EXPECT_NE(log.find("hold /dev/cpu_dma_latency at 0 us ok"), std::string::npos) << log;
  EXPECT_EQ(log.find("warning:"), std::string::npos) << log;
  EXPECT_EQ(reader->header().flags & shm::kIdleStatesAllowed, 0u);
}

}  // namespace
}  // namespace cubed::test
