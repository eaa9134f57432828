// The cube's data-ready line: sensor 1's INT1_XM on a GPIO, through libgpiod's C API. One
// header for both APIs: gpiod_data_ready_v1.cpp (libgpiod 1.6, bookworm) or
// gpiod_data_ready_v2.cpp (libgpiod 2, trixie), as the build found (CUBED_GPIOD_API). Either
// requests the line once; the loop then waits on the line's event fd with ppoll and reads the
// events into storage allocated once (the C++ bindings allocate on every wait and read).
// libgpiod stays behind DataReady and these files; the tests link a double of the C API subset
// used here (tests/hw/fake_gpiod_v1.cpp, fake_gpiod_v2.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "hw/data_ready.hpp"
#include "hw/edge_gap.hpp"

namespace cubed::hw {

struct GpioDataReadyParams {
  std::string chip = "gpiochip0";  // path, name, number or label (gpio_chip_spec.hpp)
  unsigned line_offset = 0;        // line offset on that chip (not the header pin number)
  std::string consumer = "cubed";  // shown by gpioinfo
  int64_t period_ns = 0;           // expected edge period for lost_edges(); 0 = do not count
};

class GpiodDataReady final : public DataReady {
 public:
  // Opens the chip and requests the line for rising-edge events. Throws std::runtime_error
  // naming the chip (and how it was looked up), the line and the cause.
  explicit GpiodDataReady(const GpioDataReadyParams& params);
  ~GpiodDataReady() override;
  GpiodDataReady(const GpiodDataReady&) = delete;
  GpiodDataReady& operator=(const GpiodDataReady&) = delete;

  // Drains every queued event and returns the newest, stamped by the kernel in the interrupt
  // handler (CLOCK_MONOTONIC: uAPI v1 since Linux 5.7, v2 as requested); older ones count as
  // `skipped`.
  Edge wait(int64_t timeout_ns) noexcept override;
  const char* name() const noexcept override { return name_.c_str(); }

  // Edges that never reached the queue (or overflowed it), from timestamp gaps between the
  // edges returned (edge_gap.hpp); 0 unless params.period_ns was given. Total since start.
  uint64_t lost_edges() const noexcept { return gaps_.lost; }

 private:
  std::string name_;  // "gpiochip0:17"
  EdgeGaps gaps_;
  struct Impl;  // the libgpiod API's line request and event storage
  std::unique_ptr<Impl> impl_;
};

}  // namespace cubed::hw
