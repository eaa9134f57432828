#include "loop/hardware.hpp"

#include <cmath>
#include <utility>

#include "hw/gpiod_data_ready.hpp"
#include "hw/linux_i2c_bus.hpp"
#include "hw/timerfd_data_ready.hpp"

namespace cubed::service {

Hardware open_hardware(const config::Config& config) {
  Hardware hw;
  const int64_t period_ns = config.service.period_ns();

  SimulatedBus simulated;
  if (config.bus.kind == config::BusParams::Kind::fake) {
    simulation_plugin().open(config, simulated);
    hw.simulation = std::move(simulated.simulation);
    hw.bus = std::move(simulated.bus);
  } else {
    hw.bus = std::make_unique<hw::LinuxI2cBus>(config.lsm9ds0.i2c_device, config.bus.timeout_ms);
  }

  if (config.data_ready.kind == config::DataReadyParams::Kind::timer) {
    hw::TimerfdDataReadyOptions timer;
    timer.drop_fraction = config.data_ready.drop_fraction;
    timer.drop_every_nth = config.data_ready.drop_every_nth;
    timer.delay_every_nth = config.data_ready.delay_every_nth;
    timer.delay_ns = std::llround(config.data_ready.delay_periods * static_cast<double>(period_ns));
    if (hw.simulated()) timer.drop_seed = simulated.seed;
    // On the simulated cube the line follows the fake chip's data-ready level: sensor 1's
    // accelerometer drives it (INT1_XM), and it falls when the loop reads that die's data.
    timer.data_read_ns = std::move(simulated.data_read_ns);
    hw.data_ready = std::make_unique<hw::TimerfdDataReady>(period_ns, std::move(timer));
  } else {
    hw::GpioDataReadyParams gpio;
    gpio.chip = config.data_ready.chip;
    gpio.line_offset = config.data_ready.line;
    gpio.period_ns = period_ns;  // lost edges are counted from gaps in the kernel's timestamps
    hw.data_ready = std::make_unique<hw::GpiodDataReady>(gpio);
  }
  return hw;
}

}  // namespace cubed::service
