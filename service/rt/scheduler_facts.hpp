// What the kernel's configuration does to a real-time thread, read once at start-up so that a
// refused SCHED_FIFO can be explained and the start-up log can say what the loop's CPU is set to:
// the RT bandwidth (sched(7) "Limiting the CPU usage of real-time and deadline processes"), RT
// group scheduling (CONFIG_RT_GROUP_SCHED: a cgroup's cpu.rt_runtime_us, 0 by default for a new
// cgroup, so SCHED_FIFO is refused with EPERM in it; Documentation/scheduler/sched-rt-group.rst),
// the CPU frequency governor (cpufreq's scaling_governor) and the isolated and tickless CPUs
// (/sys/devices/system/cpu/isolated, nohz_full).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cubed::rt {

struct SchedulerFacts {
  int64_t rt_runtime_us = -1;         // /proc/sys/kernel/sched_rt_runtime_us; -1 unlimited or unknown
  bool rt_group_sched = false;        // a cpu.rt_runtime_us exists in the cpu controller's hierarchy
  std::string cgroup;                 // this process's cgroup in that hierarchy, e.g. "/system.slice/cubed.service"
  std::string cgroup_dir;             // its directory, e.g. "/sys/fs/cgroup/cpu,cpuacct/system.slice/cubed.service"
  std::string controller_root;        // the hierarchy's mount point, e.g. "/sys/fs/cgroup/cpu,cpuacct"
  int64_t cgroup_rt_runtime_us = -1;  // that directory's cpu.rt_runtime_us; -1 absent
  std::vector<std::string> governors; // scaling_governor per CPU, "" where cpufreq is absent
  std::string isolated;               // CPU list, e.g. "1" or "2-3"; "" none
  std::string nohz_full;              // CPU list; "" none (or a kernel without NO_HZ_FULL)
};

// Reads the above from /proc and /sys of this process.
SchedulerFacts read_scheduler_facts();

// Whether `cpu` is in a kernel CPU list such as "0,2-3".
bool cpu_in_list(int cpu, const std::string& list);

// The operator's explanation of a SCHED_FIFO refused although the limit or the capability
// permits it: RT group scheduling with the cgroup's budget and the fix, a zero RT bandwidth, or
// (neither found) a seccomp filter such as systemd's RestrictRealtime=yes.
std::string explain_permitted_refusal(const SchedulerFacts& facts);

// One line for the start-up log about the loop's CPU (cpu -1: not pinned): its governor, whether
// it is isolated and tickless, and what to change where it is not.
std::string describe_loop_cpu(const SchedulerFacts& facts, int cpu);

}  // namespace cubed::rt
