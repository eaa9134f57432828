#include "rt/scheduler_facts.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace cubed::rt {
namespace {

std::string read_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

int64_t read_number(const std::string& path, int64_t absent) {
  const std::string text = read_line(path);
  if (text.empty()) return absent;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  return end == text.c_str() ? absent : v;
}

bool has_word(const std::string& comma_list, const std::string& word) {
  std::stringstream words(comma_list);
  for (std::string w; std::getline(words, w, ',');)
    if (w == word) return true;
  return false;
}

// The cpu controller's cgroup of this process (cgroups(7) /proc/[pid]/cgroup): the v1 line that
// names "cpu", else the v2 line "0::path".
std::string cpu_cgroup_path(bool& v1) {
  std::ifstream in("/proc/self/cgroup");
  std::string unified;
  for (std::string line; std::getline(in, line);) {
    const auto a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1);
    if (has_word(controllers, "cpu")) {
      v1 = true;
      return line.substr(b + 1);
    }
    if (line.compare(0, 3, "0::") == 0) unified = line.substr(3);
  }
  v1 = false;
  return unified;
}

// Its hierarchy's mount point and the root of the hierarchy that mount shows
// (proc(5) /proc/[pid]/mountinfo: fields 4 root, 5 mount point, then " - " fstype source options).
bool cpu_hierarchy_mount(bool v1, std::string& mount_point, std::string& mount_root) {
  std::ifstream in("/proc/self/mountinfo");
  for (std::string line; std::getline(in, line);) {
    const auto dash = line.find(" - ");
    if (dash == std::string::npos) continue;
    std::istringstream head(line.substr(0, dash)), tail(line.substr(dash + 3));
    std::string id, parent, dev, root, point, fstype, source, options;
    head >> id >> parent >> dev >> root >> point;
    tail >> fstype >> source >> options;
    if ((v1 && fstype == "cgroup" && has_word(options, "cpu")) || (!v1 && fstype == "cgroup2")) {
      mount_point = point;
      mount_root = root;
      return true;
    }
  }
  return false;
}

// The directories from the hierarchy's root down to the cgroup, for the fix.
std::vector<std::string> chain_of(const std::string& root, const std::string& cgroup) {
  std::vector<std::string> dirs;
  std::string path = root;
  std::stringstream parts(cgroup);
  for (std::string part; std::getline(parts, part, '/');) {
    if (part.empty()) continue;
    path += "/" + part;
    dirs.push_back(path);
  }
  return dirs;
}

}  // namespace

bool cpu_in_list(int cpu, const std::string& list) {
  std::stringstream ranges(list);
  for (std::string r; std::getline(ranges, r, ',');) {
    if (r.empty()) continue;
    const auto dash = r.find('-');
    const int lo = std::atoi(r.c_str());
    const int hi = dash == std::string::npos ? lo : std::atoi(r.c_str() + dash + 1);
    if (cpu >= lo && cpu <= hi) return true;
  }
  return false;
}

SchedulerFacts read_scheduler_facts() {
  SchedulerFacts f;
  f.rt_runtime_us = read_number("/proc/sys/kernel/sched_rt_runtime_us", -1);
  bool v1 = false;
  f.cgroup = cpu_cgroup_path(v1);
  std::string mount_point, mount_root;
  if (cpu_hierarchy_mount(v1, mount_point, mount_root)) {
    f.controller_root = mount_point;
    f.rt_group_sched = read_number(mount_point + "/cpu.rt_runtime_us", -2) != -2;
    std::string relative = f.cgroup;
    if (mount_root != "/" && relative.compare(0, mount_root.size(), mount_root) == 0)
      relative = relative.substr(mount_root.size());
    f.cgroup_dir = mount_point + (relative == "/" ? "" : relative);
    f.cgroup_rt_runtime_us = read_number(f.cgroup_dir + "/cpu.rt_runtime_us", -1);
  }
  const long cpus = sysconf(_SC_NPROCESSORS_CONF);
  for (long c = 0; c < cpus; ++c)
    f.governors.push_back(read_line(fmt::format("/sys/devices/system/cpu/cpu{}/cpufreq/scaling_governor", c)));
  f.isolated = read_line("/sys/devices/system/cpu/isolated");
  f.nohz_full = read_line("/sys/devices/system/cpu/nohz_full");
  if (f.nohz_full == "(null)") f.nohz_full.clear();
  return f;
}

std::string explain_permitted_refusal(const SchedulerFacts& f) {
  if (f.rt_group_sched && f.cgroup_rt_runtime_us == 0) {
    std::string fix;
    for (const std::string& dir : chain_of(f.controller_root, f.cgroup))
      fix += fmt::format("{}echo 500000 > {}/cpu.rt_runtime_us", fix.empty() ? "" : "; ", dir);
    return fmt::format(
        "the kernel has RT group scheduling (CONFIG_RT_GROUP_SCHED) and this process's cgroup {} has no "
        "real-time budget ({}/cpu.rt_runtime_us = 0), so the kernel refuses SCHED_FIFO in it; systemd does "
        "not support RT group scheduling: boot a kernel built without it (Raspberry Pi OS's kernels are), or "
        "give the cgroup and each of its parents a budget, parents first, larger than the loop's CPU share: {}",
        f.cgroup, f.cgroup_dir, fix);
  }
  if (f.rt_runtime_us == 0)
    return "/proc/sys/kernel/sched_rt_runtime_us is 0: the kernel gives real-time threads no time at all; "
           "write 950000 to it (sysctl kernel.sched_rt_runtime_us=950000)";
  return fmt::format(
      "no RT budget was found to explain it (sched_rt_runtime_us {}, cgroup {}{}): a seccomp filter refuses "
      "it, e.g. systemd's RestrictRealtime=yes in the unit or a drop-in",
      f.rt_runtime_us, f.cgroup.empty() ? "unknown" : f.cgroup,
      f.cgroup_rt_runtime_us >= 0 ? fmt::format(" with cpu.rt_runtime_us {}", f.cgroup_rt_runtime_us) : "");
}

std::string describe_loop_cpu(const SchedulerFacts& f, int cpu) {
  std::string governors;
  bool scaling = false;
  for (std::size_t c = 0; c < f.governors.size(); ++c) {
    if (cpu >= 0 && static_cast<int>(c) != cpu) continue;
    const std::string& g = f.governors[c];
    if (g.empty()) continue;
    if (!governors.empty()) governors += ", ";
    governors += fmt::format("cpu{} {}", c, g);
    scaling = scaling || g != "performance";
  }
  std::string line = cpu < 0 ? std::string("loop not pinned ([service] cpu = -1)") : fmt::format("loop on CPU {}", cpu);
  line += governors.empty() ? "; no cpufreq governor (the clock does not scale here)"
                            : "; governor " + governors +
                                  (scaling ? " (the clock scales, and on a Pi the I2C clock with the core clock: "
                                             "set the performance governor and pin core_freq)"
                                           : "");
  if (cpu >= 0) {
    const bool isolated = cpu_in_list(cpu, f.isolated), tickless = cpu_in_list(cpu, f.nohz_full);
    line += fmt::format("; {}, {}", isolated ? "isolated (isolcpus)" : "not isolated",
                        tickless ? "tickless (nohz_full)" : "ticked");
    if (!isolated)
      line += fmt::format(" (isolcpus={0} nohz_full={0} on the kernel command line give the loop the core alone)", cpu);
  } else {
    line += fmt::format("; isolated CPUs: {}", f.isolated.empty() ? "none" : f.isolated);
  }
  return line;
}

}  // namespace cubed::rt
