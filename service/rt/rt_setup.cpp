#include "rt/rt_setup.hpp"

#include <alloca.h>
#include <fcntl.h>
#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace cubed::rt {
namespace {

std::string read_text(const char* path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

uint64_t soft_limit(int resource) {
  rlimit limit{};
  if (getrlimit(resource, &limit) != 0) return 0;
  return limit.rlim_cur == RLIM_INFINITY ? Privileges::kUnlimited : uint64_t(limit.rlim_cur);
}

std::string limit_text(uint64_t value) {
  return value == Privileges::kUnlimited ? std::string("unlimited") : std::to_string(value);
}

StepResult success(std::string step) { return StepResult{std::move(step), true, false, false, 0, {}}; }

StepResult failure(std::string step, int error, std::string why) {
  std::string detail = std::strerror(error);
  if (!why.empty()) detail += " — " + why;
  return StepResult{std::move(step), false, false, false, error, std::move(detail)};
}

// Touching every page of a block that the compiler cannot prove dead.
void touch_pages(volatile unsigned char* block, size_t bytes) {
  const size_t page = size_t(sysconf(_SC_PAGESIZE));
  for (size_t i = 0; i < bytes; i += page) block[i] = 1;
}

}  // namespace

uint64_t parse_cap_eff(const std::string& proc_status_text) noexcept {
  const auto at = proc_status_text.find("CapEff:");
  if (at == std::string::npos) return 0;
  return std::strtoull(proc_status_text.c_str() + at + 7, nullptr, 16);
}

std::string Privileges::describe() const {
  return fmt::format("RLIMIT_RTPRIO {}, RLIMIT_MEMLOCK {}, CAP_SYS_NICE {}, CAP_IPC_LOCK {}",
                     limit_text(rtprio_soft),
                     memlock_soft_bytes == kUnlimited ? std::string("unlimited")
                                                      : fmt::format("{} KiB", memlock_soft_bytes / 1024),
                     cap_sys_nice() ? "yes" : "no", cap_ipc_lock() ? "yes" : "no");
}

Privileges read_privileges() {
  Privileges p;
  p.rtprio_soft = soft_limit(RLIMIT_RTPRIO);
  p.memlock_soft_bytes = soft_limit(RLIMIT_MEMLOCK);
  p.cap_eff = parse_cap_eff(read_text("/proc/self/status"));
  return p;
}

std::string explain_mlock_failure(int error, const Privileges& privileges) {
  if (error == ENOMEM || error == EPERM) {
    if (!privileges.cap_ipc_lock())
      return fmt::format(
          "RLIMIT_MEMLOCK is {} and CAP_IPC_LOCK is missing; under systemd set LimitMEMLOCK=infinity "
          "(limits.conf does not apply to services), or grant AmbientCapabilities=CAP_IPC_LOCK",
          limit_text(privileges.memlock_soft_bytes));
    return "the process holds CAP_IPC_LOCK, so the machine is short of lockable memory";
  }
  return {};
}

std::string explain_fifo_failure(int error, int priority, const Privileges& privileges,
                                 const SchedulerFacts& facts) {
  if (error == EINVAL) return "SCHED_FIFO priorities are 1..99";
  if (error != EPERM) return {};
  const bool limit_allows = privileges.rtprio_soft == Privileges::kUnlimited ||
                            privileges.rtprio_soft >= uint64_t(priority);
  if (!limit_allows && !privileges.cap_sys_nice())
    return fmt::format(
        "RLIMIT_RTPRIO is {} and CAP_SYS_NICE is missing; under systemd set LimitRTPRIO={} or "
        "AmbientCapabilities=CAP_SYS_NICE (limits.conf does not apply to services), and do not set "
        "RestrictRealtime=yes",
        limit_text(privileges.rtprio_soft), priority);
  // Permitted by limit or capability and still refused: the kernel's RT budget, or a filter.
  return fmt::format("permitted ({}), yet refused: {}", privileges.describe(), explain_permitted_refusal(facts));
}

// mlockall: every page the process has or will map stays in RAM, so the loop never takes a
// major page fault (ms on an SD card) on code, data or stack. MCL_FUTURE covers later mappings.
StepResult lock_memory(const Privileges& privileges) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    StepResult ok = success("mlockall");
    // With MCL_FUTURE every later mapping counts against the limit: past it, malloc fails.
    if (!privileges.cap_ipc_lock() && privileges.memlock_soft_bytes != Privileges::kUnlimited)
      ok.detail = fmt::format("locked, but RLIMIT_MEMLOCK is {} bytes without CAP_IPC_LOCK: allocations past "
                              "it will fail; set LimitMEMLOCK=infinity",
                              privileges.memlock_soft_bytes);
    return ok;
  }
  const int error = errno;
  return failure("mlockall(MCL_CURRENT|MCL_FUTURE)", error, explain_mlock_failure(error, privileges));
}

// glibc gives memory back to the kernel when the top of the heap is free (trim) and serves big
// blocks with their own mmap; both make a later malloc fault and enter the kernel again. With
// trimming and mmap off, the heap reserved below stays mapped and locked for the whole run.
StepResult disable_malloc_trim_and_mmap() {
  if (mallopt(M_TRIM_THRESHOLD, -1) != 1) return failure("mallopt(M_TRIM_THRESHOLD, -1)", EINVAL, {});
  if (mallopt(M_MMAP_MAX, 0) != 1) return failure("mallopt(M_MMAP_MAX, 0)", EINVAL, {});
  return success("mallopt(M_TRIM_THRESHOLD=-1, M_MMAP_MAX=0)");
}

// With MCL_FUTURE the stack is locked as it grows, but growing still faults once per page; one
// deep touch now moves those faults out of the loop's first cycles.
StepResult prefault_stack(size_t kib) {
  const size_t bytes = kib * 1024;
  auto* block = static_cast<unsigned char*>(alloca(bytes));
  touch_pages(block, bytes);
  return success(fmt::format("prefault stack {} KiB", kib));
}

// Grow the heap once and touch it: after free() the pages stay (no trim, no mmap, locked), so
// allocations made before the loop starts, and any the loop's libraries make, do not fault.
StepResult reserve_heap(size_t kib) {
  const size_t bytes = kib * 1024;
  auto* block = static_cast<unsigned char*>(std::malloc(bytes));
  if (block == nullptr) return failure(fmt::format("reserve heap {} KiB", kib), ENOMEM, {});
  touch_pages(block, bytes);
  std::free(block);
  return success(fmt::format("reserve heap {} KiB", kib));
}

// SCHED_FIFO: the thread runs as soon as its wake-up arrives and until it blocks, ahead of every
// normal task. Priority 80 sits above PREEMPT_RT's irq threads (50) unless the GPIO's irq thread
// is raised on purpose (docs). sched_setscheduler(0) changes the calling thread only.
StepResult set_fifo_priority(int priority, const Privileges& privileges, const SchedulerFacts& facts) {
  const std::string step = fmt::format("SCHED_FIFO priority {}", priority);
  sched_param param{};
  param.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) return success(step);
  const int error = errno;
  return failure(step, error, explain_fifo_failure(error, priority, privileges, facts));
}

// Pinning keeps the loop's cache and TLB warm and lets the operator isolate that core
// (isolcpus=, irqaffinity=) for it; migrations between cores cost tens of µs.
StepResult pin_to_cpu(int cpu) {
  if (cpu < 0) {
    StepResult skipped = success("CPU affinity (not requested)");
    skipped.skipped = true;
    return skipped;
  }
  const std::string step = fmt::format("pin to CPU {}", cpu);
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu >= CPU_SETSIZE) return failure(step, EINVAL, "beyond CPU_SETSIZE");
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof(set), &set) == 0) return success(step);
  const int error = errno;
  return failure(step, error,
                 error == EINVAL ? fmt::format("this machine has CPUs 0..{} online (or the cpuset of "
                                               "the service excludes CPU {})", online - 1, cpu)
                                 : std::string{});
}

CpuDmaLatency::~CpuDmaLatency() {
  if (fd_ >= 0) close(fd_);
}

CpuDmaLatency::CpuDmaLatency(CpuDmaLatency&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

CpuDmaLatency& CpuDmaLatency::operator=(CpuDmaLatency&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

StepResult CpuDmaLatency::hold() {
  const char* step = "hold /dev/cpu_dma_latency at 0 us";
  StepResult r = success(step);
  if (fd_ < 0) {
    const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    const int32_t zero = 0;  // the PM QoS interface takes a binary s32 in µs
    if (fd < 0) {
      const int error = errno;
      r = failure(step, error,
                  error == EACCES || error == EPERM
                      ? "the device is root-only (mode 0600) unless the udev rule 60-cubed.rules gives it to "
                        "user cubed; deep idle states stay allowed, which lengthens wake-ups"
                      : "deep idle states stay allowed, which lengthens wake-ups");
    } else if (write(fd, &zero, sizeof(zero)) != ssize_t(sizeof(zero))) {
      const int error = errno;
      close(fd);
      r = failure(step, error, {});
    } else {
      fd_ = fd;
    }
  }
  r.advisory = true;
  return r;
}

namespace {

// One line per failed step of the given kind.
std::string failed_lines(const std::vector<StepResult>& steps, bool advisory) {
  std::string text;
  for (const auto& s : steps) {
    if (s.ok || s.skipped || s.advisory != advisory) continue;
    if (!text.empty()) text += '\n';
    text += s.step + ": " + s.detail;
  }
  return text;
}

}  // namespace

bool RtSetupResult::all_ok() const noexcept {
  for (const auto& s : steps)
    if (!s.ok && !s.skipped && !s.advisory) return false;
  return true;
}

std::string RtSetupResult::failures() const { return failed_lines(steps, false); }

std::string RtSetupResult::warnings() const { return failed_lines(steps, true); }

std::string RtSetupResult::summary() const {
  std::string text;
  for (const auto& s : steps) {
    if (!text.empty()) text += ", ";
    text += s.step + (s.skipped ? " skipped" : s.ok ? " ok" : s.advisory ? " failed (warning)" : " FAILED");
  }
  return text;
}

RtSetupResult setup_realtime(const RtOptions& options) {
  RtSetupResult result;
  result.privileges = read_privileges();
  result.scheduler = read_scheduler_facts();
  // mallopt before mlockall/reserve so the reserved heap is not an mmap that free() would unmap.
  result.steps.push_back(disable_malloc_trim_and_mmap());
  result.steps.push_back(lock_memory(result.privileges));
  result.steps.push_back(reserve_heap(options.heap_reserve_kib));
  result.steps.push_back(prefault_stack(options.stack_prefault_kib));
  result.steps.push_back(pin_to_cpu(options.cpu));
  result.steps.push_back(set_fifo_priority(options.priority, result.privileges, result.scheduler));
  if (options.hold_cpu_dma_latency) result.steps.push_back(result.dma_latency.hold());
  return result;
}

std::string KernelInfo::summary() const {
  return fmt::format("Linux {} {} ({})", release, version,
                     preempt_rt ? "PREEMPT_RT" : "not PREEMPT_RT: expect worse latency tails");
}

KernelInfo kernel_info() {
  KernelInfo info;
  utsname names{};
  if (uname(&names) == 0) {
    info.release = names.release;
    info.version = names.version;
  }
  const std::string realtime = read_text("/sys/kernel/realtime");
  info.preempt_rt = (!realtime.empty() && realtime[0] == '1') ||
                    info.version.find("PREEMPT_RT") != std::string::npos;
  return info;
}

}  // namespace cubed::rt
