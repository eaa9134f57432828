// [service] [shm] [bus] [bus.sensor1] [bus.sensor2] [data_ready] -> ServiceParams, ShmParams,
// BusParams, DataReadyParams and the bus part of lsm9ds0::Params (device, addresses, plan). Ranges: service_params.hpp.
#include <fmt/format.h>

#include <cubed/shm/names.hpp>

#include "config/sections.hpp"
#include "lsm9ds0/config_table.hpp"

namespace cubed::config {
namespace {

static_assert(1000.0 / lsm9ds0::configured_odr_hz(0, lsm9ds0::Die::accel) == ServiceParams::kChipPeriodMs,
              "the service's period is sensor 1's accelerometer's conversion period");

bool valid_shm_name(const std::string& name) { return shm::valid_name(name); }

bool valid_device_path(const std::string& path) { return path.size() > 5 && path.rfind("/dev/", 0) == 0; }

bool non_empty(const std::string& text) { return !text.empty(); }

void read_sensor_addresses(TableReader& bus, const char* key, lsm9ds0::SensorParams& sensor) {
  TableReader table = bus.table(key);
  table.i2c_address("gyro_address", sensor.gyro_address);
  table.i2c_address("accel_address", sensor.accel_address);
  table.finish();
}

}  // namespace

void read_service(TableReader& root, Config& config) {
  ServiceParams& s = config.service;
  TableReader service = root.table("service");
  service.number_exactly("period_ms", s.period_ms, ServiceParams::kChipPeriodMs, "milliseconds",
                         fmt::format(": the loop's clock is sensor 1's accelerometer's data-ready, and the driver "
                                     "sets that die to {} Hz (lsm9ds0/config_table.hpp)",
                                     lsm9ds0::configured_odr_hz(0, lsm9ds0::Die::accel)));
  const std::optional<std::string> deadline_text = service.string_value("deadline_ms");
  if (deadline_text) {
    std::string word;
    service.string("deadline_ms", word, [](const std::string& w) { return w == "auto"; },
                   fmt::format("\"auto\" or a number of milliseconds in (0, period_ms = {}]", s.period_ms));
    s.deadline_auto = true;
  } else if (service.has("deadline_ms")) {
    service.number("deadline_ms", s.deadline_ms, {0, 100, true}, "milliseconds");
    if (s.deadline_ms > s.period_ms)
      service.fail("deadline_ms", fmt::format("{}", s.deadline_ms),
                   fmt::format("expected \"auto\" or a number of milliseconds in (0, period_ms = {}]", s.period_ms));
    s.deadline_auto = false;
  }
  service.integer("priority", s.priority, 1, 99, "SCHED_FIFO priority");
  service.integer("cpu", s.cpu, -1, 1023, "CPU number (-1 = no pinning)");
  service.boolean("allow_non_rt", s.allow_non_rt);
  service.boolean("cpu_dma_latency", s.cpu_dma_latency);
  service.boolean("watchdog", s.watchdog);
  service.finish();

  TableReader shm = root.table("shm");
  shm.string("name", config.shm.name, valid_shm_name, "a POSIX shared-memory name: " + shm::name_rule());
  shm.string("motor_channel", config.shm.motor_channel,
             [](const std::string& n) { return n.empty() || valid_shm_name(n); },
             "\"\" or a POSIX shared-memory name: " + shm::name_rule());
  shm.finish();

  TableReader bus = root.table("bus");
  BusParams& b = config.bus;
  bus.require("kind", "\"linux\" or \"fake\"");
  bus.choice("kind", b.kind, {{"linux", BusParams::Kind::linux_i2c}, {"fake", BusParams::Kind::fake}});
  if (b.kind != BusParams::Kind::fake) {
    for (const char* key : {"emulate_bus_time", "controller", "transfer_overhead_us", "core_clock_scaling"})
      if (bus.has(key)) bus.fail(key, {}, "applies only to bus.kind = \"fake\"");
  }
  bus.boolean("emulate_bus_time", b.emulate_bus_time);
  bus.choice("controller", b.controller,
             {{"bcm2835", hw::I2cAdapterModel::bcm2835},
              {"designware", hw::I2cAdapterModel::designware},
              {"generic", hw::I2cAdapterModel::generic}});
  bus.integer("transfer_overhead_us", b.transfer_overhead_us, 0, 1000, "number of microseconds");
  bus.choice("core_clock_scaling", b.core_clock_scaling,
             {{"none", hw::CoreClockScaling::none}, {"pi3", hw::CoreClockScaling::pi3}, {"pi4", hw::CoreClockScaling::pi4}});
  bus.integer("timeout_ms", b.timeout_ms, 10, 1000, "number of milliseconds");
  if (b.timeout_ms % 10 != 0)
    bus.fail("timeout_ms", std::to_string(b.timeout_ms),
             "expected a multiple of 10 ms in [10, 1000] (I2C_TIMEOUT counts in units of 10 ms)");
  bus.choice("transfer_plan", config.lsm9ds0.transfer_plan,
             {{"auto", hw::I2cPlanRequest::automatic},
              {"combined", hw::I2cPlanRequest::combined},
              {"per_transaction", hw::I2cPlanRequest::per_transaction}});
  bus.string("device", config.lsm9ds0.i2c_device, valid_device_path,
             "an I2C character device path such as \"/dev/i2c-1\"");
  read_sensor_addresses(bus, "sensor1", config.lsm9ds0.sensors[0]);
  read_sensor_addresses(bus, "sensor2", config.lsm9ds0.sensors[1]);
  bus.finish();

  DataReadyParams& d = config.data_ready;
  TableReader data_ready = root.table("data_ready");
  data_ready.require("kind", "\"gpio\" or \"timer\"");
  data_ready.choice("kind", d.kind, {{"gpio", DataReadyParams::Kind::gpio}, {"timer", DataReadyParams::Kind::timer}});
  if (d.kind == DataReadyParams::Kind::gpio) {
    data_ready.require("chip", "a gpiochip path, name or label, e.g. \"gpiochip0\"");
    data_ready.require("line", "the line offset of the IMU's data-ready pin on that chip");
  } else {
    for (const char* key : {"chip", "line"})
      if (data_ready.has(key)) data_ready.fail(key, {}, "applies only to data_ready.kind = \"gpio\"");
  }
  // A timer is the simulated cube's data-ready: on the real chips it would read them out of
  // step with their conversions (and with a clock of its own), so the real bus takes only the line.
  if (d.kind == DataReadyParams::Kind::timer && b.kind == BusParams::Kind::linux_i2c)
    data_ready.fail("kind", "\"timer\"",
                    "expected \"gpio\" with bus.kind = \"linux\": a timer is the simulated cube's data-ready "
                    "(bus.kind = \"fake\"); the real chips are read on their own data-ready line");
  if (d.kind == DataReadyParams::Kind::gpio) {
    // Fault injection is the fake line's: a real line loses edges by itself.
    for (const char* key : {"drop_fraction", "drop_every_nth", "delay_every_nth", "delay_periods"})
      if (data_ready.has(key)) data_ready.fail(key, {}, "applies only to data_ready.kind = \"timer\" (fault injection)");
  }
  data_ready.string("chip", d.chip, non_empty, "a gpiochip path, name or label, e.g. \"gpiochip0\"");
  data_ready.integer("line", d.line, 0, 1023, "line offset");
  data_ready.number("timeout_periods", d.timeout_periods, {1, 2, true, true}, "periods");
  data_ready.number("drop_fraction", d.drop_fraction, {0, 0.5}, "");
  data_ready.integer("drop_every_nth", d.drop_every_nth, 0, 1'000'000, "edge count");
  data_ready.integer("delay_every_nth", d.delay_every_nth, 0, 1'000'000, "edge count");
  data_ready.number("delay_periods", d.delay_periods, {0, 1, true, true}, "periods");
  data_ready.finish();
}

}  // namespace cubed::config
