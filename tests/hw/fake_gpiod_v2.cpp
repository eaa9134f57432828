// A test double of the libgpiod 2 C API subset that the data-ready backend and GpioOutput call
// (service/hw/*_v2.cpp, clients/balancer/gpio_output_v2.cpp): the same function names and
// signatures (compiled against the real <gpiod.h> 2.1, so they are checked), linked into their
// tests instead of libgpiod, over the kernel model of fake_gpio_kernel.hpp with uAPI v2's
// rules. It stands for the kernel's /dev too: gpiochip_device_paths() lists the declared chips.
// Where libgpiod 2.1 itself decides something (defaults, limits, errno), the double does as its
// lib/*.c do. Control: fake_gpiod.hpp.
#include <gpiod.h>

#include <algorithm>
#include <cerrno>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fake_gpio_kernel.hpp"
#include "fake_gpiod.hpp"
#include "hw/gpiod_chip.hpp"

namespace cubed::test::fake_gpiod {
const FullQueueDrops kFullQueueDrops = FullQueueDrops::oldest;  // linereq_put_event
const int kApi = 2;
const char* const kVersion = "2.1-double";
}  // namespace cubed::test::fake_gpiod

namespace fake = cubed::test::fake_gpiod;
using fake::g_chips;
using fake::g_options;
using fake::g_record;

namespace {

constexpr std::size_t kConsumerMax = 31;           // GPIO_MAX_NAME_SIZE - 1 (request-config.c)
constexpr std::size_t kEventBufferDefault = 64;    // edge-event.c: capacity 0
constexpr std::size_t kEventBufferMax = 64 * 16;   // EVENT_BUFFER_MAX_CAPACITY: GPIO_V2_LINES_MAX * 16

// An object the library allocates; configs_alive counts settings and configs apart.
template <class T, class... Args>
T* make(bool config, Args&&... args) {
  ++g_record.objects_alive;
  if (config) ++g_record.configs_alive;
  return new T{std::forward<Args>(args)...};
}
template <class T>
void destroy(T* object, bool config) {
  if (object == nullptr) return;
  --g_record.objects_alive;
  if (config) --g_record.configs_alive;
  delete object;
}

}  // namespace

struct gpiod_chip {
  fake::Chip info;
};

struct gpiod_chip_info {
  std::string name;
  std::string label;
  std::size_t lines = 0;
};

// line-settings.c gpiod_line_settings_reset: the defaults.
struct gpiod_line_settings {
  gpiod_line_direction direction = GPIOD_LINE_DIRECTION_AS_IS;
  gpiod_line_edge edge = GPIOD_LINE_EDGE_NONE;
  bool active_low = false;
  gpiod_line_bias bias = GPIOD_LINE_BIAS_AS_IS;
  gpiod_line_clock event_clock = GPIOD_LINE_CLOCK_MONOTONIC;
  bool event_clock_set = false;  // the double's: set_event_clock was called
  gpiod_line_value output_value = GPIOD_LINE_VALUE_INACTIVE;
};

struct gpiod_line_config {
  std::vector<std::pair<unsigned, gpiod_line_settings>> lines;  // copies, as line-config.c keeps
};

struct gpiod_request_config {
  std::string consumer;
};

struct gpiod_line_request {
  unsigned offset = 0;
  gpiod_line_settings settings;
  std::unique_ptr<fake::KernelLine> kernel;
  gpiod_line_value value = GPIOD_LINE_VALUE_INACTIVE;  // logical, of an output
};

struct gpiod_edge_event {
  gpiod_edge_event_type type = GPIOD_EDGE_EVENT_RISING_EDGE;
  uint64_t timestamp_ns = 0;
  unsigned offset = 0;
  unsigned long global_seqno = 0;
  unsigned long line_seqno = 0;
};

// Storage for `capacity` events, allocated here once (edge-event.c); reads only fill it.
struct gpiod_edge_event_buffer {
  std::size_t capacity = 0;
  std::size_t num_events = 0;
  std::vector<gpiod_edge_event> events;
  std::vector<fake::KernelEvent> data;  // what read(2) returns (struct gpio_v2_line_event)
};

namespace {

fake::Direction to_record(gpiod_line_direction d) {
  switch (d) {
    case GPIOD_LINE_DIRECTION_INPUT: return fake::Direction::input;
    case GPIOD_LINE_DIRECTION_OUTPUT: return fake::Direction::output;
    default: return fake::Direction::as_is;
  }
}
fake::EdgeDetection to_record(gpiod_line_edge e) {
  switch (e) {
    case GPIOD_LINE_EDGE_RISING: return fake::EdgeDetection::rising;
    case GPIOD_LINE_EDGE_FALLING: return fake::EdgeDetection::falling;
    case GPIOD_LINE_EDGE_BOTH: return fake::EdgeDetection::both;
    default: return fake::EdgeDetection::none;
  }
}
fake::Bias to_record(gpiod_line_bias b) {
  switch (b) {
    case GPIOD_LINE_BIAS_DISABLED: return fake::Bias::disabled;
    case GPIOD_LINE_BIAS_PULL_DOWN: return fake::Bias::pull_down;
    case GPIOD_LINE_BIAS_PULL_UP: return fake::Bias::pull_up;
    default: return fake::Bias::as_is;
  }
}

fake::EventClock to_record(gpiod_line_clock c) {
  switch (c) {
    case GPIOD_LINE_CLOCK_REALTIME: return fake::EventClock::realtime;
    case GPIOD_LINE_CLOCK_HTE: return fake::EventClock::hte;
    default: return fake::EventClock::monotonic;
  }
}

bool valid_value(gpiod_line_value v) { return v == GPIOD_LINE_VALUE_INACTIVE || v == GPIOD_LINE_VALUE_ACTIVE; }

// line-settings.c: a value out of range resets the setting to its default and fails (EINVAL).
template <class E>
int set_setting(E& setting, E value, bool valid, E fallback) {
  if (!valid) {
    setting = fallback;
    errno = EINVAL;
    return -1;
  }
  setting = value;
  return 0;
}

// The kernel's checks of a request (gpiolib-cdev.c linereq_create, gpio_v2_line_flags_validate).
int request_error(gpiod_chip* chip, unsigned offset, const gpiod_line_settings& s) {
  if (offset >= chip->info.lines) return EINVAL;  // gpio_device_get_desc
  if (g_options.request_errno != 0) return g_options.request_errno;
  if (s.edge != GPIOD_LINE_EDGE_NONE && s.direction != GPIOD_LINE_DIRECTION_INPUT) return EINVAL;  // explicit input
  if (s.event_clock == GPIOD_LINE_CLOCK_HTE) return EOPNOTSUPP;  // a kernel without CONFIG_HTE
  if (fake::KernelLine::in_use(chip->info.path, offset)) return EBUSY;
  return 0;
}

}  // namespace

namespace cubed::hw {

// The double's /dev: the declared chips, in their order.
std::vector<std::string> gpiochip_device_paths() {
  std::vector<std::string> paths;
  for (const auto& c : g_chips) paths.push_back(c.path);
  return paths;
}

}  // namespace cubed::hw

extern "C" {

gpiod_chip* gpiod_chip_open(const char* path) {
  for (const auto& c : g_chips) {
    if (c.path == path) {
      ++g_record.chips_open;
      return new gpiod_chip{c};
    }
  }
  errno = ENOENT;  // internal.c gpiod_check_gpiochip_device: lstat fails
  return nullptr;
}

void gpiod_chip_close(gpiod_chip* chip) {
  if (chip == nullptr) return;
  --g_record.chips_open;
  delete chip;
}

gpiod_chip_info* gpiod_chip_get_info(gpiod_chip* chip) {
  return make<gpiod_chip_info>(false, chip->info.name, chip->info.label, std::size_t{chip->info.lines});
}
void gpiod_chip_info_free(gpiod_chip_info* info) { destroy(info, false); }
const char* gpiod_chip_info_get_name(gpiod_chip_info* info) { return info->name.c_str(); }
const char* gpiod_chip_info_get_label(gpiod_chip_info* info) { return info->label.c_str(); }
size_t gpiod_chip_info_get_num_lines(gpiod_chip_info* info) { return info->lines; }

gpiod_line_settings* gpiod_line_settings_new(void) { return make<gpiod_line_settings>(true); }
void gpiod_line_settings_free(gpiod_line_settings* settings) { destroy(settings, true); }

int gpiod_line_settings_set_direction(gpiod_line_settings* settings, enum gpiod_line_direction direction) {
  return set_setting(settings->direction, direction,
                     direction >= GPIOD_LINE_DIRECTION_AS_IS && direction <= GPIOD_LINE_DIRECTION_OUTPUT,
                     GPIOD_LINE_DIRECTION_AS_IS);
}

int gpiod_line_settings_set_edge_detection(gpiod_line_settings* settings, enum gpiod_line_edge edge) {
  return set_setting(settings->edge, edge, edge >= GPIOD_LINE_EDGE_NONE && edge <= GPIOD_LINE_EDGE_BOTH,
                     GPIOD_LINE_EDGE_NONE);
}

int gpiod_line_settings_set_event_clock(gpiod_line_settings* settings, enum gpiod_line_clock event_clock) {
  const int r = set_setting(settings->event_clock, event_clock,
                            event_clock >= GPIOD_LINE_CLOCK_MONOTONIC && event_clock <= GPIOD_LINE_CLOCK_HTE,
                            GPIOD_LINE_CLOCK_MONOTONIC);
  settings->event_clock_set = r == 0;
  return r;
}

int gpiod_line_settings_set_bias(gpiod_line_settings* settings, enum gpiod_line_bias bias) {
  return set_setting(settings->bias, bias,  // line-settings.c: UNKNOWN is a state, not a setting
                     bias >= GPIOD_LINE_BIAS_AS_IS && bias <= GPIOD_LINE_BIAS_PULL_DOWN && bias != GPIOD_LINE_BIAS_UNKNOWN,
                     GPIOD_LINE_BIAS_AS_IS);
}

void gpiod_line_settings_set_active_low(gpiod_line_settings* settings, bool active_low) {
  settings->active_low = active_low;
}

int gpiod_line_settings_set_output_value(gpiod_line_settings* settings, enum gpiod_line_value value) {
  return set_setting(settings->output_value, value, valid_value(value), GPIOD_LINE_VALUE_INACTIVE);
}

gpiod_line_config* gpiod_line_config_new(void) { return make<gpiod_line_config>(true); }
void gpiod_line_config_free(gpiod_line_config* config) { destroy(config, true); }

int gpiod_line_config_add_line_settings(gpiod_line_config* config, const unsigned int* offsets, size_t num_offsets,
                                        gpiod_line_settings* settings) {
  if (offsets == nullptr || num_offsets == 0) {
    errno = EINVAL;
    return -1;
  }
  const gpiod_line_settings copy = settings != nullptr ? *settings : gpiod_line_settings{};
  for (std::size_t i = 0; i < num_offsets; ++i) {
    std::erase_if(config->lines, [o = offsets[i]](const auto& l) { return l.first == o; });
    config->lines.emplace_back(offsets[i], copy);
  }
  return 0;
}

gpiod_request_config* gpiod_request_config_new(void) { return make<gpiod_request_config>(true); }
void gpiod_request_config_free(gpiod_request_config* config) { destroy(config, true); }

void gpiod_request_config_set_consumer(gpiod_request_config* config, const char* consumer) {
  config->consumer = consumer == nullptr ? "" : std::string(consumer).substr(0, kConsumerMax);
}

gpiod_line_request* gpiod_chip_request_lines(gpiod_chip* chip, gpiod_request_config* req_cfg,
                                             gpiod_line_config* line_cfg) {
  // The double requests one line at a time, all that cubed asks for.
  if (line_cfg == nullptr || line_cfg->lines.size() != 1) {
    errno = EINVAL;
    return nullptr;
  }
  const auto& [offset, settings] = line_cfg->lines.front();
  if (const int err = request_error(chip, offset, settings); err != 0) {
    errno = err;
    return nullptr;
  }
  auto* request = make<gpiod_line_request>(false);
  request->offset = offset;
  request->settings = settings;
  // The double's signal has rising edges only: any edge detection sees them.
  request->kernel = std::make_unique<fake::KernelLine>(chip->info.path, offset, settings.edge != GPIOD_LINE_EDGE_NONE);
  request->value = settings.output_value;
  if (settings.direction == GPIOD_LINE_DIRECTION_OUTPUT) {
    const int invert = settings.active_low ? 1 : 0;
    request->kernel->drive((request->value == GPIOD_LINE_VALUE_ACTIVE ? 1 : 0) ^ invert, to_record(settings.bias));
  }
  ++g_record.requests;
  g_record.offset = offset;
  g_record.consumer = req_cfg != nullptr ? req_cfg->consumer : "";
  g_record.direction = to_record(settings.direction);
  g_record.edge = to_record(settings.edge);
  g_record.event_clock = to_record(settings.event_clock);
  g_record.event_clock_explicit = settings.event_clock_set;
  g_record.active_low = settings.active_low;
  g_record.bias = to_record(settings.bias);
  g_record.initial_value = g_record.value = settings.direction == GPIOD_LINE_DIRECTION_OUTPUT ? request->value : 0;
  return request;
}

void gpiod_line_request_release(gpiod_line_request* request) {
  if (request == nullptr) return;
  if (request->settings.direction == GPIOD_LINE_DIRECTION_OUTPUT) g_record.value_at_release = request->value;
  ++g_record.releases;
  destroy(request, false);
}

int gpiod_line_request_get_fd(gpiod_line_request* request) { return request->kernel->fd(); }

int gpiod_line_request_set_value(gpiod_line_request* request, unsigned int offset, enum gpiod_line_value value) {
  if (offset != request->offset || !valid_value(value)) {  // line-request.c offset_to_bit, gpiod_set_output_value
    errno = EINVAL;
    return -1;
  }
  if (request->settings.direction != GPIOD_LINE_DIRECTION_OUTPUT) {  // gpiolib drives outputs only
    errno = EPERM;
    return -1;
  }
  request->value = value;
  request->kernel->set_level((value == GPIOD_LINE_VALUE_ACTIVE ? 1 : 0) ^ (request->settings.active_low ? 1 : 0));
  g_record.value = value;
  ++g_record.values_set;
  return 0;
}

gpiod_edge_event_buffer* gpiod_edge_event_buffer_new(size_t capacity) {
  if (capacity == 0) capacity = kEventBufferDefault;
  capacity = std::min(capacity, kEventBufferMax);
  auto* buffer = make<gpiod_edge_event_buffer>(false);
  buffer->capacity = capacity;
  buffer->events.resize(capacity);
  buffer->data.resize(capacity);
  ++g_record.event_buffers_new;
  g_record.event_buffer_capacity = capacity;
  return buffer;
}

void gpiod_edge_event_buffer_free(gpiod_edge_event_buffer* buffer) { destroy(buffer, false); }

size_t gpiod_edge_event_buffer_get_capacity(gpiod_edge_event_buffer* buffer) { return buffer->capacity; }
size_t gpiod_edge_event_buffer_get_num_events(gpiod_edge_event_buffer* buffer) { return buffer->num_events; }

gpiod_edge_event* gpiod_edge_event_buffer_get_event(gpiod_edge_event_buffer* buffer, unsigned long index) {
  if (index >= buffer->num_events) {
    errno = EINVAL;
    return nullptr;
  }
  return &buffer->events[index];
}

// edge-event.c gpiod_edge_event_buffer_read_fd: one read(2) into the buffer's own storage.
int gpiod_line_request_read_edge_events(gpiod_line_request* request, gpiod_edge_event_buffer* buffer,
                                        size_t max_events) {
  if (buffer == nullptr) {
    errno = EINVAL;
    return -1;
  }
  max_events = std::min(max_events, buffer->capacity);
  const int n = request->kernel->read(buffer->data.data(), static_cast<unsigned>(max_events));
  if (n < 0) return -1;
  buffer->num_events = static_cast<std::size_t>(n);
  for (std::size_t i = 0; i < buffer->num_events; ++i) {
    const fake::KernelEvent& k = buffer->data[i];
    buffer->events[i] = {GPIOD_EDGE_EVENT_RISING_EDGE, static_cast<uint64_t>(k.timestamp_ns), request->offset,
                         k.seqno, k.line_seqno};
  }
  return n;
}

enum gpiod_edge_event_type gpiod_edge_event_get_event_type(gpiod_edge_event* event) { return event->type; }
uint64_t gpiod_edge_event_get_timestamp_ns(gpiod_edge_event* event) { return event->timestamp_ns; }
unsigned int gpiod_edge_event_get_line_offset(gpiod_edge_event* event) { return event->offset; }
unsigned long gpiod_edge_event_get_global_seqno(gpiod_edge_event* event) { return event->global_seqno; }
unsigned long gpiod_edge_event_get_line_seqno(gpiod_edge_event* event) { return event->line_seqno; }

const char* gpiod_api_version(void) { return fake::kVersion; }

}  // extern "C"
