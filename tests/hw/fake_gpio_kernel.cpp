#include "fake_gpio_kernel.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <utility>

namespace cubed::test::fake_gpiod {

std::vector<Chip> g_chips;
Options g_options;
Record g_record;

namespace {

constexpr int64_t kNsPerS = 1'000'000'000;

// One pin of the hardware, in memory every process forked from this one shares.
struct SharedPin {
  char chip[64];
  unsigned offset;
  int output;
  int level;
  int bias;
  int holder;
};
constexpr int kPins = 256;

SharedPin* map_pins() {
  void* p = ::mmap(nullptr, sizeof(SharedPin) * kPins, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    std::perror("fake_gpio_kernel: mmap of the shared pin table");
    std::abort();
  }
  return static_cast<SharedPin*>(p);
}
// Mapped at static initialisation: before main, so before any fork of a test.
SharedPin* const g_pins = map_pins();

int find_pin(const std::string& chip, unsigned offset, bool create) {
  for (int i = 0; i < kPins; ++i) {
    if (g_pins[i].chip[0] == '\0') {
      if (!create) return -1;
      std::snprintf(g_pins[i].chip, sizeof g_pins[i].chip, "%s", chip.c_str());
      g_pins[i].offset = offset;
      return i;
    }
    if (g_pins[i].offset == offset && chip == g_pins[i].chip) return i;
  }
  return -1;
}

// The kernel releases a process's lines as its files close in do_exit, before it is a zombie.
bool alive(int pid) {
  if (pid == 0) return false;
  if (pid == ::getpid()) return true;
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string comm_and_rest;
  std::getline(stat, comm_and_rest);
  const auto paren = comm_and_rest.rfind(')');
  return paren == std::string::npos || paren + 2 >= comm_and_rest.size() || comm_and_rest[paren + 2] != 'Z';
}

}  // namespace

void reset(std::vector<Chip> chips, Options options) {
  g_chips = std::move(chips);
  g_options = options;
  g_record = Record{};
  std::memset(g_pins, 0, sizeof(SharedPin) * kPins);
}

const Record& record() { return g_record; }

LineState line_state(const std::string& chip_path, unsigned offset) {
  const int i = find_pin(chip_path, offset, false);
  if (i < 0) return {};
  const SharedPin& p = g_pins[i];
  return {p.output != 0, p.level, static_cast<Bias>(p.bias), alive(p.holder) ? p.holder : 0};
}

namespace {

std::vector<KernelLine*> g_lines;  // requested, on any chip

timespec to_timespec(int64_t ns) { return {static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)}; }

}  // namespace

KernelLine::KernelLine(std::string chip_path, unsigned offset, bool edges)
    : chip_path_(std::move(chip_path)), offset_(offset) {
  g_lines.push_back(this);
  pin_ = find_pin(chip_path_, offset_, true);
  if (pin_ >= 0) g_pins[pin_].holder = ::getpid();
  // Blocking, as the anon inode of a request is (O_RDONLY | O_CLOEXEC): the backend sets O_NONBLOCK.
  fd_ = ::timerfd_create(CLOCK_MONOTONIC, TFD_CLOEXEC);
  if (!edges || !g_options.line_toggles) return;
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  const int64_t p = g_options.period_ns;
  const int64_t now_ns = int64_t{now.tv_sec} * kNsPerS + now.tv_nsec;
  first_edge_ns_ = (now_ns / p + 1) * p;
  itimerspec spec{};
  spec.it_value = to_timespec(first_edge_ns_);
  spec.it_interval = to_timespec(p);
  ::timerfd_settime(fd_, TFD_TIMER_ABSTIME, &spec, nullptr);
}

KernelLine::~KernelLine() {
  std::erase(g_lines, this);
  // Released: an output keeps driving its last level (the Pi's pinctrl does not revert it).
  if (pin_ >= 0 && g_pins[pin_].holder == ::getpid()) g_pins[pin_].holder = 0;
  if (fd_ >= 0) ::close(fd_);
}

bool KernelLine::in_use(const std::string& chip_path, unsigned offset) noexcept {
  if (std::any_of(g_lines.begin(), g_lines.end(),
                  [&](const KernelLine* l) { return l->chip_path_ == chip_path && l->offset_ == offset; }))
    return true;
  const int i = find_pin(chip_path, offset, false);
  return i >= 0 && alive(g_pins[i].holder);  // held by another live process
}

void KernelLine::drive(int physical_level, Bias bias) noexcept {
  if (pin_ < 0) return;
  g_pins[pin_].output = 1;
  g_pins[pin_].bias = static_cast<int>(bias);
  g_pins[pin_].level = physical_level;
}

void KernelLine::set_level(int physical_level) noexcept {
  if (pin_ >= 0) g_pins[pin_].level = physical_level;
}

KernelLine* KernelLine::by_fd(int fd) noexcept {
  const auto it = std::find_if(g_lines.begin(), g_lines.end(), [fd](const KernelLine* l) { return l->fd_ == fd; });
  return it == g_lines.end() ? nullptr : *it;
}

bool KernelLine::take_edges(bool block) noexcept {
  pollfd pfd{fd_, POLLIN, 0};
  const int r = ::poll(&pfd, 1, block ? -1 : 0);
  if (r < 0) return false;
  uint64_t expiries = 0;
  if (r == 0 || ::read(fd_, &expiries, sizeof expiries) != static_cast<ssize_t>(sizeof expiries)) return true;
  for (uint64_t i = 0; i < expiries; ++i) {
    const uint64_t k = ++edges_;
    if (g_options.drop_every_nth != 0 && k % g_options.drop_every_nth == 0) continue;  // no interrupt: no seqno
    ++line_seqno_;
    put({first_edge_ns_ + static_cast<int64_t>(k - 1) * g_options.period_ns, line_seqno_, line_seqno_});
  }
  return true;
}

void KernelLine::put(const KernelEvent& event) noexcept {
  if (count_ == kKernelQueueDepth) {
    ++g_record.queue_overflows;
    if (kFullQueueDrops == FullQueueDrops::newest) return;  // v1: kfifo_in finds no room
    head_ = (head_ + 1) % kKernelQueueDepth;                 // v2: kfifo_skip the oldest
    --count_;
  }
  fifo_[(head_ + count_) % kKernelQueueDepth] = event;
  ++count_;
}

int KernelLine::read(KernelEvent* out, unsigned max) noexcept {
  if (max == 0) {
    errno = EINVAL;
    return -1;
  }
  take_edges(false);
  while (count_ == 0) {
    const int fl = ::fcntl(fd_, F_GETFL);
    if (fl < 0) return -1;
    if ((fl & O_NONBLOCK) != 0) {
      errno = EAGAIN;
      return -1;
    }
    if (!take_edges(true)) return -1;  // wait_event_interruptible_locked: until an edge, or EINTR
  }
  unsigned n = 0;
  for (; n < max && count_ > 0; ++n) {
    out[n] = fifo_[head_];
    head_ = (head_ + 1) % kKernelQueueDepth;
    --count_;
  }
  return static_cast<int>(n);
}

}  // namespace cubed::test::fake_gpiod
