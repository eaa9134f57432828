// The control side of the libgpiod test doubles (fake_gpiod_v1.cpp for libgpiod 1.6,
// fake_gpiod_v2.cpp for libgpiod 2; the build links the one of its API): the same C functions
// the data-ready backend and GpioOutput call, on chips the test declares, over a model of the
// kernel's GPIO character device (fake_gpio_kernel.hpp): rising edges from a kernel timer at a
// period, the kernel's 16-event queue and what it does when full (which differs between the
// uAPI versions: kFullQueueDrops), edges that never reach the queue, errors on request, and a
// record of every call that matters.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace cubed::test::fake_gpiod {

struct Chip {
  std::string path;   // "/dev/gpiochip0"
  std::string name;   // "gpiochip0"
  std::string label;  // "pinctrl-bcm2711"
  unsigned lines = 54;
};

struct Options {
  int64_t period_ns = 5'000'000;  // edges at k * period (CLOCK_MONOTONIC), from the request on
  uint32_t drop_every_nth = 0;    // edge k with k % n == 0 never reaches the queue (0: none)
  int request_errno = 0;          // non-zero: the request fails with it (EBUSY: line in use)
  bool line_toggles = true;       // false: no edge ever comes (a broken wire, the wrong line)
};

// Which event a full kernel queue loses (drivers/gpio/gpiolib-cdev.c): uAPI v1's
// lineevent_irq_thread drops the new one (kfifo_in_spinlocked_noirqsave finds no room); v2's
// linereq_put_event drops the oldest to make room for it (kfifo_skip, then kfifo_in).
enum class FullQueueDrops { newest, oldest };
extern const FullQueueDrops kFullQueueDrops;
extern const int kApi;                 // 1 or 2: the libgpiod API this double implements
extern const char* const kVersion;     // what its gpiod_version_string / gpiod_api_version says

enum class Direction { as_is, input, output };
enum class EdgeDetection { none, rising, falling, both };
enum class EventClock { monotonic, realtime, hte };
enum class Bias { as_is, disabled, pull_down, pull_up };

struct Record {
  int chips_open = 0;  // opened and not yet closed
  int requests = 0;    // requests that succeeded
  int releases = 0;
  // The last successful request, as the kernel got it:
  unsigned offset = 0;
  std::string consumer;
  Direction direction = Direction::as_is;
  EdgeDetection edge = EdgeDetection::none;
  EventClock event_clock = EventClock::monotonic;
  // The request chose the clock rather than leaving it to a default (v2:
  // gpiod_line_settings_set_event_clock; v1 has CLOCK_MONOTONIC only, so its edge requests do).
  bool event_clock_explicit = false;
  bool active_low = false;
  Bias bias = Bias::as_is;
  int initial_value = 0;      // output: the logical value it was requested with
  int value = 0;              // output: the logical value now
  int values_set = 0;         // output: successful set-value calls
  int value_at_release = -1;  // output: the logical value when it was last released
  uint64_t queue_overflows = 0;    // edges the full queue lost (kFullQueueDrops says which end)
  int event_buffers_new = 0;       // v2: gpiod_edge_event_buffer_new calls (v1 has no such object)
  std::size_t event_buffer_capacity = 0;  // v2: of the last one
  int objects_alive = 0;  // v2: chip infos, settings, configs, requests, event buffers not yet freed
  int configs_alive = 0;  // v2: of which line settings, line configs and request configs
};

// Replaces the chips and options and clears the record and the line states (a new boot). Call
// before constructing the backend, and before any fork whose children share the line states.
void reset(std::vector<Chip> chips, Options options = {});
const Record& record();

// A pin as the hardware holds it, whichever process set it: kept in a MAP_SHARED mapping made
// before the first fork, so a child's writes outlive the child. As on a Raspberry Pi
// (pinctrl-bcm2835), a released output stays an output at its last level; the kernel frees a
// line when its holder's file descriptors close, at exit however it came (kill -9 included).
struct LineState {
  bool output = false;   // ever requested as an output since reset()
  int level = 0;         // physical: logical XOR the requester's active_low
  Bias bias = Bias::as_is;
  int holder_pid = 0;    // the process holding the request; 0 when released
};
LineState line_state(const std::string& chip_path, unsigned offset);

}  // namespace cubed::test::fake_gpiod
