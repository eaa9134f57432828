// A test double of the libgpiod 1.6 C API subset that the data-ready backend and GpioOutput
// call (service/hw/*_v1.cpp, clients/balancer/gpio_output_v1.cpp): the same function names
// and signatures (checked against <gpiod.h> 1.6), linked into their tests instead of libgpiod,
// over the kernel model of fake_gpio_kernel.hpp with uAPI v1's rules. Control: fake_gpiod.hpp.
#include <gpiod.h>

#include <algorithm>
#include <cerrno>
#include <memory>
#include <string>
#include <vector>

#include "fake_gpio_kernel.hpp"
#include "fake_gpiod.hpp"

namespace cubed::test::fake_gpiod {
const FullQueueDrops kFullQueueDrops = FullQueueDrops::newest;  // lineevent_irq_thread
const int kApi = 1;
const char* const kVersion = "1.6-double";
}  // namespace cubed::test::fake_gpiod

namespace fake = cubed::test::fake_gpiod;
using fake::g_chips;
using fake::g_options;
using fake::g_record;

struct gpiod_line {
  gpiod_chip* chip = nullptr;
  unsigned offset = 0;
  std::unique_ptr<fake::KernelLine> kernel;  // while requested
  bool output = false;
  bool active_low = false;
  int value = 0;  // logical, of an output
};

struct gpiod_chip {
  fake::Chip info;
  std::vector<std::unique_ptr<gpiod_line>> lines;
};

struct gpiod_chip_iter {
  std::size_t next = 0;
  gpiod_chip* current = nullptr;
};

namespace {

gpiod_chip* open_if(bool (*match)(const fake::Chip&, const char*), const char* key) {
  for (const auto& c : g_chips) {
    if (match(c, key)) {
      auto* chip = new gpiod_chip{c, {}};
      chip->lines.resize(c.lines);
      ++g_record.chips_open;
      return chip;
    }
  }
  errno = ENOENT;
  return nullptr;
}

bool request(gpiod_line* line, const char* consumer, bool edges) {
  if (g_options.request_errno != 0) {
    errno = g_options.request_errno;
    return false;
  }
  if (fake::KernelLine::in_use(line->chip->info.path, line->offset)) {
    errno = EBUSY;
    return false;
  }
  line->kernel = std::make_unique<fake::KernelLine>(line->chip->info.path, line->offset, edges);
  ++g_record.requests;
  g_record.offset = line->offset;
  g_record.consumer = consumer;
  return true;
}

}  // namespace

extern "C" {

gpiod_chip* gpiod_chip_open(const char* path) {
  return open_if([](const auto& c, const char* k) { return c.path == k; }, path);
}
gpiod_chip* gpiod_chip_open_by_name(const char* name) {
  return open_if([](const auto& c, const char* k) { return c.name == k; }, name);
}
gpiod_chip* gpiod_chip_open_by_number(unsigned int num) {
  const std::string name = "gpiochip" + std::to_string(num);
  return open_if([](const auto& c, const char* k) { return c.name == k; }, name.c_str());
}
gpiod_chip* gpiod_chip_open_by_label(const char* label) {
  return open_if([](const auto& c, const char* k) { return c.label == k; }, label);
}

void gpiod_chip_close(gpiod_chip* chip) {
  if (chip == nullptr) return;
  for (auto& l : chip->lines)
    if (l) l->kernel.reset();  // 1.6 releases a chip's lines when it closes
  --g_record.chips_open;
  delete chip;
}

const char* gpiod_chip_name(gpiod_chip* chip) { return chip->info.name.c_str(); }
const char* gpiod_chip_label(gpiod_chip* chip) { return chip->info.label.c_str(); }
unsigned int gpiod_chip_num_lines(gpiod_chip* chip) { return chip->info.lines; }

gpiod_line* gpiod_chip_get_line(gpiod_chip* chip, unsigned int offset) {
  if (offset >= chip->lines.size()) {
    errno = EINVAL;
    return nullptr;
  }
  if (!chip->lines[offset]) {
    chip->lines[offset] = std::make_unique<gpiod_line>();
    chip->lines[offset]->chip = chip;
    chip->lines[offset]->offset = offset;
  }
  return chip->lines[offset].get();
}

// uAPI v1 events: an input (lineevent_create: gpiod_direction_input), stamped CLOCK_MONOTONIC.
int gpiod_line_request_rising_edge_events(gpiod_line* line, const char* consumer) {
  if (!request(line, consumer, true)) return -1;
  line->output = false;
  g_record.direction = fake::Direction::input;
  g_record.edge = fake::EdgeDetection::rising;
  g_record.event_clock = fake::EventClock::monotonic;
  g_record.event_clock_explicit = true;
  g_record.active_low = false;
  return 0;
}

int gpiod_line_request_output_flags(gpiod_line* line, const char* consumer, int flags, int default_val) {
  if (!request(line, consumer, false)) return -1;
  line->output = true;
  line->active_low = (flags & GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW) != 0;
  line->value = default_val != 0 ? 1 : 0;
  // gpiod_line_request_bulk: at most one bias flag (EINVAL otherwise).
  const int bias_flags = flags & (GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE | GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN |
                                  GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP);
  fake::Bias bias = fake::Bias::as_is;
  if (bias_flags == GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE) bias = fake::Bias::disabled;
  else if (bias_flags == GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN) bias = fake::Bias::pull_down;
  else if (bias_flags == GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP) bias = fake::Bias::pull_up;
  else if (bias_flags != 0) {
    line->kernel.reset();
    --g_record.requests;
    errno = EINVAL;
    return -1;
  }
  line->kernel->drive(line->value ^ (line->active_low ? 1 : 0), bias);
  g_record.direction = fake::Direction::output;
  g_record.edge = fake::EdgeDetection::none;
  g_record.event_clock_explicit = false;
  g_record.active_low = line->active_low;
  g_record.bias = bias;
  g_record.initial_value = g_record.value = line->value;
  return 0;
}

int gpiod_line_set_value(gpiod_line* line, int value) {
  if (!line->kernel || !line->output) {
    errno = EPERM;
    return -1;
  }
  line->value = value != 0 ? 1 : 0;
  line->kernel->set_level(line->value ^ (line->active_low ? 1 : 0));
  g_record.value = line->value;
  ++g_record.values_set;
  return 0;
}

int gpiod_line_event_get_fd(gpiod_line* line) { return line->kernel ? line->kernel->fd() : -1; }

void gpiod_line_release(gpiod_line* line) {
  if (!line->kernel) return;
  if (line->output) g_record.value_at_release = line->value;
  line->kernel.reset();
  ++g_record.releases;
}

int gpiod_line_event_read_fd_multiple(int fd, gpiod_line_event* events, unsigned int num) {
  fake::KernelLine* line = fake::KernelLine::by_fd(fd);
  if (line == nullptr) {
    errno = EBADF;
    return -1;
  }
  fake::KernelEvent batch[fake::kKernelQueueDepth];
  const int n = line->read(batch, std::min<unsigned>(num, fake::kKernelQueueDepth));
  for (int i = 0; i < n; ++i) {
    const int64_t t = batch[i].timestamp_ns;
    events[i].ts = {static_cast<time_t>(t / 1'000'000'000), static_cast<long>(t % 1'000'000'000)};
    events[i].event_type = GPIOD_LINE_EVENT_RISING_EDGE;
  }
  return n;
}

gpiod_chip_iter* gpiod_chip_iter_new(void) { return new gpiod_chip_iter{}; }

gpiod_chip* gpiod_chip_iter_next(gpiod_chip_iter* iter) {
  if (iter->current != nullptr) gpiod_chip_close(iter->current);
  iter->current = nullptr;
  if (iter->next >= g_chips.size()) return nullptr;
  iter->current = gpiod_chip_open(g_chips[iter->next++].path.c_str());
  return iter->current;
}

void gpiod_chip_iter_free(gpiod_chip_iter* iter) {
  if (iter->current != nullptr) gpiod_chip_close(iter->current);
  delete iter;
}

const char* gpiod_version_string(void) { return fake::kVersion; }

}  // extern "C"
