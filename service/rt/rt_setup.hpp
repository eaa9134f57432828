// Real-time process set-up, one function per step (model: cactus-rt).
// Each step reports its own outcome, so that a failure says exactly which call failed, with
// which errno, and what the operator changes to fix it ("Operation not permitted" for
// SCHED_FIFO, EPERM without CAP_SYS_NICE or RLIMIT_RTPRIO, sched_setscheduler(2), is the most
// common first-run failure).
//
// None of this is real-time code: call it once, before the loop starts, on the loop's thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "rt/scheduler_facts.hpp"

namespace cubed::rt {

// What the process may do, read before trying (so a failure can be explained, not just reported).
struct Privileges {
  static constexpr uint64_t kUnlimited = UINT64_MAX;
  uint64_t rtprio_soft = 0;       // RLIMIT_RTPRIO: highest SCHED_FIFO priority without CAP_SYS_NICE
  uint64_t memlock_soft_bytes = 0;  // RLIMIT_MEMLOCK: kUnlimited or bytes mlockall may lock
  uint64_t cap_eff = 0;           // CapEff bit mask from /proc/self/status
  bool cap_sys_nice() const noexcept { return (cap_eff >> 23) & 1U; }  // CAP_SYS_NICE = 23
  bool cap_ipc_lock() const noexcept { return (cap_eff >> 14) & 1U; }  // CAP_IPC_LOCK = 14
  std::string describe() const;  // "RLIMIT_RTPRIO 0, RLIMIT_MEMLOCK 8 MiB, CAP_SYS_NICE no, ..."
};

Privileges read_privileges();
// The CapEff hex mask out of the text of /proc/<pid>/status; 0 when the line is absent.
uint64_t parse_cap_eff(const std::string& proc_status_text) noexcept;

struct StepResult {
  std::string step;    // "mlockall", "SCHED_FIFO priority 80", ...
  bool ok = false;
  bool skipped = false;  // not requested (e.g. cpu = -1): neither ok nor a failure
  // An optimisation, not a condition of real time: failing it is a warning, never a refusal
  // (holding /dev/cpu_dma_latency shortens wake-ups; the loop is real-time without it).
  bool advisory = false;
  int error = 0;       // errno of the failing call
  std::string detail;  // why it failed and what to change; on success empty or a warning
};

struct RtOptions {
  int priority = 80;             // SCHED_FIFO 1..99; PREEMPT_RT's irq threads run at 50
  int cpu = 1;                   // CPU to pin the loop's thread to; -1 = leave affinity alone
  size_t stack_prefault_kib = 256;  // stack depth the loop may use, touched once so it never faults
  size_t heap_reserve_kib = 4096;   // heap grown and touched once; trimming is off, so it stays
  bool hold_cpu_dma_latency = true;  // keep /dev/cpu_dma_latency at 0 like cyclictest
};

// Holds /dev/cpu_dma_latency open at 0 µs: the kernel keeps CPUs out of deep idle states (whose
// exit latency is tens to hundreds of µs) for as long as the file is open. Closing restores it.
class CpuDmaLatency {
 public:
  CpuDmaLatency() = default;
  ~CpuDmaLatency();
  CpuDmaLatency(CpuDmaLatency&& other) noexcept;
  CpuDmaLatency& operator=(CpuDmaLatency&& other) noexcept;
  CpuDmaLatency(const CpuDmaLatency&) = delete;
  CpuDmaLatency& operator=(const CpuDmaLatency&) = delete;

  StepResult hold();  // opens and writes 0; idempotent; an advisory step
  bool held() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

struct RtSetupResult {
  Privileges privileges;
  SchedulerFacts scheduler;
  std::vector<StepResult> steps;
  CpuDmaLatency dma_latency;  // keep the result alive as long as the loop runs

  bool all_ok() const noexcept;  // every step that real time needs is ok or skipped
  // One line per failed required step: "SCHED_FIFO priority 80: Operation not permitted — ...".
  std::string failures() const;
  // One line per failed advisory step (the caller logs them as warnings and carries on).
  std::string warnings() const;
  // Every step on one line for the start-up log: "mlockall ok, ..., SCHED_FIFO priority 80
  // FAILED, hold /dev/cpu_dma_latency at 0 us failed (warning)".
  std::string summary() const;
};

// The steps, in the order setup_realtime() runs them.
StepResult lock_memory(const Privileges& privileges);    // mlockall(MCL_CURRENT | MCL_FUTURE)
StepResult disable_malloc_trim_and_mmap();               // mallopt(M_TRIM_THRESHOLD/M_MMAP_MAX)
StepResult prefault_stack(size_t kib);
StepResult reserve_heap(size_t kib);
StepResult set_fifo_priority(int priority, const Privileges& privileges,  // this thread only
                             const SchedulerFacts& facts);
StepResult pin_to_cpu(int cpu);                                            // this thread only

// All of the above, each attempted even if an earlier one failed (so one run lists every problem).
RtSetupResult setup_realtime(const RtOptions& options);

// The operator-facing explanation of a failed sched_setscheduler (pure: unit-tested).
std::string explain_fifo_failure(int error, int priority, const Privileges& privileges,
                                 const SchedulerFacts& facts);
// The operator-facing explanation of a failed mlockall (pure: unit-tested).
std::string explain_mlock_failure(int error, const Privileges& privileges);

struct KernelInfo {
  bool preempt_rt = false;
  std::string release;  // uname -r
  std::string version;  // uname -v, e.g. "#1 SMP PREEMPT_RT ..."
  std::string summary() const;  // "Linux 6.12.1 (PREEMPT_RT)" or "... (not PREEMPT_RT: ...)"
};

// PREEMPT_RT if /sys/kernel/realtime reads 1 (present since the RT patch set) or uname -v says
// PREEMPT_RT; the two can disagree only on odd kernels, either suffices.
KernelInfo kernel_info();

}  // namespace cubed::rt
