// rt_setup: the explanations an operator sees on failure, and the steps' real effects.
// Steps that change the whole process (mlockall, mallopt, setuid) run in a forked child
// (gtest death-test machinery) so they do not change the test process itself.
#include "rt/rt_setup.hpp"

#include <sched.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>

namespace cubed::rt {
namespace {

constexpr uint64_t kCapSysNice = uint64_t(1) << 23;
constexpr uint64_t kCapIpcLock = uint64_t(1) << 14;

TEST(Privileges, ParsesCapEffFromProcStatus) {
  const std::string status = "Name:\tcubed\nCapInh:\t0000000000000000\nCapPrm:\t0000000000804000\n"
                             "CapEff:\t0000000000800000\nCapBnd:\t000001ffffffffff\n";
  const uint64_t eff = parse_cap_eff(status);
  EXPECT_EQ(eff, 0x800000U);
  Privileges p;
  p.cap_eff = eff;
  EXPECT_TRUE(p.cap_sys_nice());
  EXPECT_FALSE(p.cap_ipc_lock());
  EXPECT_EQ(parse_cap_eff("Name:\tx\n"), 0U);
}

TEST(Privileges, ReadsThisProcess) {
  const Privileges p = read_privileges();
  rlimit limit{};
  ASSERT_EQ(getrlimit(RLIMIT_RTPRIO, &limit), 0);
  EXPECT_EQ(p.rtprio_soft, limit.rlim_cur == RLIM_INFINITY ? Privileges::kUnlimited : limit.rlim_cur);
  EXPECT_NE(p.describe().find("RLIMIT_RTPRIO"), std::string::npos);
}

SchedulerFacts no_rt_groups(int64_t rt_runtime_us) {
  SchedulerFacts f;
  f.rt_runtime_us = rt_runtime_us;
  f.cgroup = "/system.slice/cubed.service";
  return f;
}

// A v1 cpu hierarchy with RT group scheduling, the service's cgroup without a budget.
SchedulerFacts rt_group_without_budget() {
  SchedulerFacts f = no_rt_groups(950000);
  f.rt_group_sched = true;
  f.controller_root = "/sys/fs/cgroup/cpu,cpuacct";
  f.cgroup_dir = f.controller_root + f.cgroup;
  f.cgroup_rt_runtime_us = 0;
  return f;
}

TEST(ExplainFifoFailure, NamesTheLimitTheCapabilityAndTheSystemdFix) {
  Privileges p;  // RLIMIT_RTPRIO 0, no capabilities: the usual first run as a service user
  const std::string why = explain_fifo_failure(EPERM, 80, p, no_rt_groups(950000));
  EXPECT_NE(why.find("RLIMIT_RTPRIO is 0"), std::string::npos) << why;
  EXPECT_NE(why.find("CAP_SYS_NICE is missing"), std::string::npos) << why;
  EXPECT_NE(why.find("LimitRTPRIO=80"), std::string::npos) << why;
  EXPECT_NE(why.find("limits.conf does not apply"), std::string::npos) << why;
}

TEST(ExplainFifoFailure, PermittedButRefusedNamesRtGroupSchedulingTheCgroupAndTheFix) {
  Privileges p;
  p.cap_eff = kCapSysNice;
  const std::string why = explain_fifo_failure(EPERM, 80, p, rt_group_without_budget());
  EXPECT_NE(why.find("RT group scheduling (CONFIG_RT_GROUP_SCHED)"), std::string::npos) << why;
  EXPECT_NE(why.find("/sys/fs/cgroup/cpu,cpuacct/system.slice/cubed.service/cpu.rt_runtime_us = 0"), std::string::npos)
      << why;
  EXPECT_NE(why.find("systemd does not support RT group scheduling"), std::string::npos) << why;
  // The fix, parents first: a child's budget cannot exceed its parent's.
  const auto parent = why.find("echo 500000 > /sys/fs/cgroup/cpu,cpuacct/system.slice/cpu.rt_runtime_us");
  const auto child = why.find("echo 500000 > /sys/fs/cgroup/cpu,cpuacct/system.slice/cubed.service/cpu.rt_runtime_us");
  ASSERT_NE(parent, std::string::npos) << why;
  ASSERT_NE(child, std::string::npos) << why;
  EXPECT_LT(parent, child);
  p.cap_eff = 0;
  p.rtprio_soft = 99;  // the limit alone permits it, too
  EXPECT_NE(explain_fifo_failure(EPERM, 80, p, rt_group_without_budget()).find("CONFIG_RT_GROUP_SCHED"),
            std::string::npos);
  EXPECT_NE(explain_fifo_failure(EPERM, 80, p, no_rt_groups(0)).find("sched_rt_runtime_us is 0"), std::string::npos);
  // Nothing in the kernel's budgets explains it: a seccomp filter does.
  EXPECT_NE(explain_fifo_failure(EPERM, 80, p, no_rt_groups(950000)).find("RestrictRealtime=yes"), std::string::npos);
  p.rtprio_soft = 50;  // below the requested priority: not permitted
  EXPECT_NE(explain_fifo_failure(EPERM, 80, p, no_rt_groups(950000)).find("RLIMIT_RTPRIO is 50"), std::string::npos);
  EXPECT_NE(explain_fifo_failure(EINVAL, 0, p, no_rt_groups(950000)).find("1..99"), std::string::npos);
}

TEST(CpuList, ReadsTheKernelsRanges) {
  EXPECT_TRUE(cpu_in_list(1, "1"));
  EXPECT_TRUE(cpu_in_list(3, "0,2-3"));
  EXPECT_FALSE(cpu_in_list(1, "0,2-3"));
  EXPECT_FALSE(cpu_in_list(0, ""));
}

TEST(DescribeLoopCpu, GovernorIsolationAndWhatToChange) {
  SchedulerFacts f;
  f.governors = {"ondemand", "performance"};
  f.isolated = "1";
  f.nohz_full = "1";
  EXPECT_EQ(describe_loop_cpu(f, 1), "loop on CPU 1; governor cpu1 performance; isolated (isolcpus), tickless (nohz_full)");
  const std::string scaling = describe_loop_cpu(f, 0);
  EXPECT_NE(scaling.find("governor cpu0 ondemand (the clock scales"), std::string::npos) << scaling;
  EXPECT_NE(scaling.find("not isolated, ticked (isolcpus=0 nohz_full=0"), std::string::npos) << scaling;
  f.governors = {"", ""};
  EXPECT_NE(describe_loop_cpu(f, -1).find("loop not pinned ([service] cpu = -1); no cpufreq governor"), std::string::npos);
  EXPECT_NE(describe_loop_cpu(f, -1).find("isolated CPUs: 1"), std::string::npos);
}

TEST(SchedulerFacts, ReadsThisMachine) {
  const SchedulerFacts f = read_scheduler_facts();
  EXPECT_EQ(f.governors.size(), static_cast<std::size_t>(sysconf(_SC_NPROCESSORS_CONF)));
  EXPECT_FALSE(f.cgroup.empty()) << "every process is in a cgroup (/proc/self/cgroup)";
  if (f.rt_group_sched) {
    // Every cgroup of a hierarchy with RT group scheduling has the file.
    EXPECT_FALSE(f.cgroup_dir.empty());
    EXPECT_NE(f.cgroup_rt_runtime_us, -1) << f.cgroup_dir;
  }
  std::printf("sched_rt_runtime_us %lld, RT group scheduling %s, cgroup %s (%s, cpu.rt_runtime_us %lld); %s\n",
              static_cast<long long>(f.rt_runtime_us), f.rt_group_sched ? "yes" : "no", f.cgroup.c_str(),
              f.cgroup_dir.c_str(), static_cast<long long>(f.cgroup_rt_runtime_us), describe_loop_cpu(f, 0).c_str());
}

TEST(ExplainMlockFailure, NamesLimitMemlock) {
  Privileges p;
  p.memlock_soft_bytes = 8 * 1024 * 1024;
  const std::string why = explain_mlock_failure(ENOMEM, p);
  EXPECT_NE(why.find("RLIMIT_MEMLOCK is 8388608"), std::string::npos) << why;
  EXPECT_NE(why.find("LimitMEMLOCK=infinity"), std::string::npos) << why;
  p.cap_eff = kCapIpcLock;
  EXPECT_EQ(explain_mlock_failure(ENOMEM, p).find("LimitMEMLOCK"), std::string::npos);
}

// The scheduling steps change only the calling thread: run them on a throw-away thread.
template <typename F>
StepResult on_own_thread(F step) {
  StepResult result;
  std::thread([&] { result = step(); }).join();
  return result;
}

long minor_faults();

[[noreturn]] void fifo_without_permission_child() {
    const rlimit zero{0, 0};
    if (setrlimit(RLIMIT_RTPRIO, &zero) != 0 || setgid(65534) != 0 || setuid(65534) != 0)
      std::_Exit(3);
    const StepResult r = set_fifo_priority(80, read_privileges(), read_scheduler_facts());
    std::fprintf(stderr, "%s: %s\n", r.step.c_str(), r.detail.c_str());
    std::_Exit(!r.ok && r.error == EPERM ? 0 : 1);
  }

[[noreturn]] void reserve_heap_child() {
    if (!disable_malloc_trim_and_mmap().ok || !reserve_heap(16 * 1024).ok) std::_Exit(2);
    const long before = minor_faults();
    auto* block = static_cast<volatile unsigned char*>(std::malloc(4 << 20));
    for (size_t i = 0; i < (4 << 20); i += 4096) block[i] = 1;
    std::free(const_cast<unsigned char*>(block));
    const long faults = minor_faults() - before;
    std::fprintf(stderr, "faults %ld\n", faults);
    std::_Exit(faults < 64 ? 0 : 1);
  }

[[noreturn]] void setup_realtime_child() {
    RtOptions options;
    options.cpu = 0;
    options.priority = 10;
    const RtSetupResult r = setup_realtime(options);
    bool good = r.steps.size() == 7;
    for (const StepResult& s : r.steps) {
      good = good && !s.step.empty() && (s.ok || s.skipped || !s.detail.empty());
      std::fprintf(stderr, "step %s: %s %s\n", s.step.c_str(), s.ok ? "ok" : "FAILED", s.detail.c_str());
    }
    good = good && (r.all_ok() == r.failures().empty());
    good = good && r.summary().find("mlockall") != std::string::npos;
    std::_Exit(good ? 0 : 1);
  }

TEST(SetFifoPriority, InvalidPriorityFailsNamingTheStep) {
  const StepResult r = on_own_thread([] { return set_fifo_priority(0, read_privileges(), read_scheduler_facts()); });
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, EINVAL);
  EXPECT_EQ(r.step, "SCHED_FIFO priority 0");
  EXPECT_NE(r.detail.find("1..99"), std::string::npos) << r.detail;
}

TEST(SetFifoPriority, WithoutPermissionSaysExactlyWhy) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  // Child: RLIMIT_RTPRIO 0, then become `nobody` (drops every capability), then try FIFO 80.
  EXPECT_EXIT(fifo_without_permission_child(),
      testing::ExitedWithCode(0),
      "SCHED_FIFO priority 80: Operation not permitted .* RLIMIT_RTPRIO is 0 and CAP_SYS_NICE is missing");
}

TEST(PinToCpu, MinusOneIsSkippedAndAMissingCpuIsExplained) {
  const StepResult skipped = pin_to_cpu(-1);
  EXPECT_TRUE(skipped.skipped);
  const StepResult r = on_own_thread([] { return pin_to_cpu(1000); });
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, EINVAL);
  EXPECT_NE(r.detail.find("online"), std::string::npos) << r.detail;
  // A CPU this process may run on (a container's cpuset need not include CPU 0).
  cpu_set_t allowed;
  ASSERT_EQ(sched_getaffinity(0, sizeof(allowed), &allowed), 0);
  int cpu = 0;
  while (!CPU_ISSET(cpu, &allowed)) ++cpu;
  const StepResult pinned = on_own_thread([cpu] {
    StepResult r = pin_to_cpu(cpu);
    cpu_set_t now;
    if (r.ok && (sched_getaffinity(0, sizeof(now), &now) != 0 || CPU_COUNT(&now) != 1 || !CPU_ISSET(cpu, &now)))
      r.ok = false;  // the call said ok but the thread is not pinned
    return r;
  });
  EXPECT_TRUE(pinned.ok) << pinned.detail;
}

long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

TEST(ReserveHeap, LaterAllocationsDoNotFault) {
  // A 4 MiB block is 1024 pages; after the reserve they are already mapped and stay so.
  EXPECT_EXIT(reserve_heap_child(),
      testing::ExitedWithCode(0), "faults");
}

TEST(PrefaultStack, Succeeds) { EXPECT_TRUE(prefault_stack(256).ok); }

TEST(SetupRealtime, ReportsEveryStepAndExplainsEachFailure) {
  EXPECT_EXIT(setup_realtime_child(),
      testing::ExitedWithCode(0), "step mlockall");
}

TEST(SetupResult, AFailedAdvisoryStepIsAWarningAndNeverARefusal) {
  RtSetupResult r;
  r.steps.push_back({"mlockall", true, false, false, 0, {}});
  r.steps.push_back({"hold /dev/cpu_dma_latency at 0 us", false, false, true, EACCES, "Permission denied"});
  EXPECT_TRUE(r.all_ok()) << "the service runs: cpu_dma_latency is an optimisation";
  EXPECT_EQ(r.failures(), "");
  EXPECT_EQ(r.warnings(), "hold /dev/cpu_dma_latency at 0 us: Permission denied");
  EXPECT_EQ(r.summary(), "mlockall ok, hold /dev/cpu_dma_latency at 0 us failed (warning)");
  r.steps.push_back({"SCHED_FIFO priority 80", false, false, false, EPERM, "Operation not permitted"});
  EXPECT_FALSE(r.all_ok());
  EXPECT_EQ(r.failures(), "SCHED_FIFO priority 80: Operation not permitted");
}

[[noreturn]] void dma_latency_as_nobody_child() {
  if (setgid(65534) != 0 || setuid(65534) != 0) std::_Exit(2);
  CpuDmaLatency hold;
  const StepResult r = hold.hold();
  std::fprintf(stderr, "%s: %s %s\n", r.step.c_str(), r.ok ? "ok" : "failed", r.detail.c_str());
  std::_Exit(!r.ok && r.advisory && !hold.held() ? 0 : 1);
}

TEST(CpuDmaLatency, AnUnprivilegedUserIsToldAboutTheUdevRule) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  if (access("/dev/cpu_dma_latency", F_OK) != 0) GTEST_SKIP() << "this kernel has no /dev/cpu_dma_latency";
  EXPECT_EXIT(dma_latency_as_nobody_child(), testing::ExitedWithCode(0),
              "hold /dev/cpu_dma_latency at 0 us: failed Permission denied .*60-cubed.rules");
}

TEST(KernelInfo, ReportsUnameAndRtState) {
  const KernelInfo k = kernel_info();
  utsname names{};
  ASSERT_EQ(uname(&names), 0);
  EXPECT_EQ(k.release, names.release);
  EXPECT_NE(k.summary().find(k.preempt_rt ? "(PREEMPT_RT)" : "not PREEMPT_RT"), std::string::npos);
}

}  // namespace
}  // namespace cubed::rt
