// The configuration loader: the shipped files load, defaults apply, and every kind of error
// (unknown key, wrong type, out of range, syntax, missing file, missing required key,
// inconsistent values) gives one message naming file, line, column and the full dotted key.
#include "config/config.hpp"

#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <gtest/gtest.h>

#include "config/config_file.hpp"
#include "config/dropin_writer.hpp"
#include "config/timing_advice.hpp"
#include "estimator/param_table.hpp"
#include "sim/plant_params.hpp"
#include "sim/sensor_model_params.hpp"
#include "sim/sim_config.hpp"

namespace cubed::config {
namespace {

std::string source_dir() {
  const char* dir = std::getenv("CUBED_SOURCE_DIR");
  return dir ? dir : ".";
}

// The smallest valid file: the two required keys.
const std::string kMinimal = "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n";

// The error message for `text` parsed as `name`, or a test failure if it loads.
// As cubed checks a file with bus.kind = "fake": the service's loader, then the simulator's.
std::string error_of(const std::string& text, const std::string& name = "test.toml") {
  try {
    (void)sim::read_sim_config(parse_config(text, name));
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded without error:\n" << text;
  return {};
}

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

TEST(ShippedFiles, CubedTomlDescribesTheHardware) {
  const Config c = load_config(source_dir() + "/config/cubed.toml");
  EXPECT_EQ(c.bus.kind, BusParams::Kind::linux_i2c);
  EXPECT_EQ(c.lsm9ds0.i2c_device, "/dev/i2c-1");
  EXPECT_EQ(c.data_ready.kind, DataReadyParams::Kind::gpio);
  EXPECT_EQ(c.data_ready.chip, "gpiochip0");
  EXPECT_EQ(c.data_ready.line, 17U);
  EXPECT_EQ(c.lsm9ds0.sensors[0].gyro_address, 0x6B);
  EXPECT_EQ(c.lsm9ds0.sensors[0].accel_address, 0x1D);
  EXPECT_EQ(c.lsm9ds0.sensors[1].gyro_address, 0x6A);
  EXPECT_EQ(c.lsm9ds0.sensors[1].accel_address, 0x1E);
  EXPECT_EQ(c.service.priority, 80);
  EXPECT_FALSE(c.service.allow_non_rt);
  EXPECT_DOUBLE_EQ(c.estimator.nominal_period_s, 0.005);
  EXPECT_EQ(c.calibration.sensor[1].gyro.axis[0].sign, -1.0);
}

TEST(ShippedFiles, SimTomlDescribesTheSimulatedCube) {
  const Config c = load_config(source_dir() + "/config/sim.toml");
  EXPECT_EQ(c.bus.kind, BusParams::Kind::fake);
  EXPECT_TRUE(c.bus.emulate_bus_time);
  EXPECT_EQ(c.bus.controller, hw::I2cAdapterModel::bcm2835);
  EXPECT_EQ(c.lsm9ds0.transfer_plan, hw::I2cPlanRequest::automatic);
  EXPECT_EQ(c.data_ready.kind, DataReadyParams::Kind::timer);
  EXPECT_DOUBLE_EQ(c.service.period_ms, 5.0);
  EXPECT_EQ(c.service.cpu, -1);
  EXPECT_EQ(c.shm.name, "/cubed.sim");
  const sim::SimConfig simulated = sim::read_sim_config(c);
  EXPECT_EQ(simulated.command_channel, "/cubed.sim.command");
  EXPECT_DOUBLE_EQ(simulated.sensors.chips[1].radius_m, 0.12);
  EXPECT_EQ(simulated.sensors.chips[0].axis_sign[0], -1);
  EXPECT_DOUBLE_EQ(simulated.sensors.chips[0].gyro_zero_rate_dps[2], 0.48);
  EXPECT_DOUBLE_EQ(simulated.plant.theta_deg, 1.5);
}

TEST(ShippedFiles, CheckConfigSaysOk) {
  std::ostringstream out;
  EXPECT_EQ(check_config(source_dir() + "/config/sim.toml", out), 0);
  EXPECT_CONTAINS(out.str(), "sim.toml: ok");
}

// The shipped files are the operator's documentation: a comment directly above every key.
TEST(ShippedFiles, EveryKeyHasACommentAbove) {
  // bridge.toml (cube-bridge) is small; the service's files have dozens of keys.
  const std::pair<const char*, int> files[] = {{"/config/cubed.toml", 20}, {"/config/sim.toml", 20}, {"/config/bridge.toml", 7}};
  for (const auto& [name, min_keys] : files) {
    std::ifstream in(source_dir() + name);
    ASSERT_TRUE(in) << name;
    std::string line, previous;
    int number = 0, keys = 0;
    while (std::getline(in, line)) {
      ++number;
      const bool is_key = !line.empty() && std::islower(static_cast<unsigned char>(line[0])) &&
                          line.find('=') != std::string::npos;
      if (is_key) {
        ++keys;
        EXPECT_EQ(previous.rfind('#', 0), 0U) << name << ":" << number << ": " << line << " has no comment above";
      }
      previous = line;
    }
    EXPECT_GT(keys, min_keys) << name;
  }
}

TEST(Defaults, AbsentKeysKeepTheStructsDefaults) {
  const Config c = parse_config(kMinimal, "minimal.toml");
  const ServiceParams s;
  EXPECT_EQ(c.service.period_ms, s.period_ms);
  EXPECT_EQ(c.service.deadline_ms, s.deadline_ms);
  EXPECT_EQ(c.service.deadline_auto, s.deadline_auto);
  EXPECT_EQ(c.service.priority, s.priority);
  EXPECT_EQ(c.service.cpu, s.cpu);
  EXPECT_EQ(c.service.allow_non_rt, s.allow_non_rt);
  EXPECT_EQ(c.shm.name, "/cubed.state");
  EXPECT_EQ(c.data_ready.timeout_periods, 1.25);
  const lsm9ds0::Params l;
  EXPECT_EQ(c.lsm9ds0.i2c_device, l.i2c_device);
  EXPECT_EQ(c.lsm9ds0.sensors[1].accel_address, l.sensors[1].accel_address);
  EXPECT_EQ(c.lsm9ds0.bus_clock_hz, l.bus_clock_hz);
  const estimator::Params e;
  EXPECT_EQ(c.estimator.r1_m, e.r1_m);
  EXPECT_EQ(c.estimator.snap_psd_rad2_s9, e.snap_psd_rad2_s9);
  EXPECT_EQ(c.estimator.mode, e.mode);
  EXPECT_EQ(c.calibration.sensor[0].accel.axis[2].scale, 1.0);
  const sim::SimConfig simulated = sim::read_sim_config(c);
  const sim::PlantParams p;
  EXPECT_EQ(simulated.plant.substep_s, p.substep_s);
  const sim::SensorModelParams m;
  EXPECT_EQ(simulated.sensors.chips[1].accel_offset_mg, m.chips[1].accel_offset_mg);
  EXPECT_EQ(simulated.sensors.seed, m.seed);
}

TEST(Defaults, IntegersAreAcceptedAsNumbersButNotTheOtherWay) {
  EXPECT_DOUBLE_EQ(parse_config("[service]\nperiod_ms = 5\n" + kMinimal, "t").service.period_ms, 5.0);
  EXPECT_CONTAINS(error_of("[service]\npriority = 80.0\n" + kMinimal),
                  "test.toml:2:1: service.priority = 80: expected an integer SCHED_FIFO priority in [1, 99]");
}

TEST(Errors, OutOfRangeNamesFileLineKeyFoundAndExpected) {
  std::string text = kMinimal;  // 4 lines
  for (int i = 5; i < 11; ++i) text += "# line " + std::to_string(i) + "\n";
  text += "[service]\npriority = 0\n";  // lines 11, 12
  EXPECT_EQ(error_of(text, "config/sim.toml"),
            "config/sim.toml:12:1: service.priority = 0: expected an integer SCHED_FIFO priority in [1, 99]");
}

TEST(Errors, UnknownKeyNamesItAndListsTheKnownOnes) {
  const std::string e = error_of(kMinimal + "[service]\n  perod_ms = 5\n");
  EXPECT_CONTAINS(e, "test.toml:6:3: service.perod_ms: unknown key");
  EXPECT_CONTAINS(e, "period_ms");
  EXPECT_CONTAINS(error_of(kMinimal + "[servce]\nperiod_ms = 5\n"), "test.toml:5:2: servce: unknown key");
  EXPECT_CONTAINS(error_of(kMinimal + "[calibration.sensor3.accel]\nsign = [1, 1, 1]\n"),
                  "calibration.sensor3: unknown key");
  EXPECT_CONTAINS(error_of(kMinimal + "[sim.plant]\nmass = 1\n"), "test.toml:6:1: sim.plant.mass: unknown key");
}

TEST(Errors, WrongTypeSaysWhatWasFoundAndExpected) {
  EXPECT_CONTAINS(error_of(kMinimal + "[service]\nperiod_ms = \"5\"\n"),
                  "test.toml:6:1: service.period_ms = \"5\": expected 5 (milliseconds)");
  EXPECT_CONTAINS(error_of(kMinimal + "[service]\nallow_non_rt = 1\n"),
                  "service.allow_non_rt = 1: expected true or false");
  EXPECT_CONTAINS(error_of("service = 3\n" + kMinimal), "test.toml:1:1: service = 3: expected a table");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"spi\"\n[data_ready]\nkind = \"timer\"\n"),
                  "test.toml:2:1: bus.kind = \"spi\": expected \"linux\" or \"fake\"");
}

TEST(Errors, SyntaxErrorNamesFileLineAndColumn) {
  const std::string e = error_of("[bus]\nkind = \"fake\"\n[service\nperiod_ms = 5\n");
  EXPECT_EQ(e.rfind("test.toml:3:", 0), 0U) << e;
  EXPECT_CONTAINS(e, "TOML syntax error");
}

TEST(Errors, MissingFileNamesIt) {
  const std::string path = "/nonexistent/cubed.toml";
  try {
    load_config(path);
    FAIL() << "loaded a missing file";
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "/nonexistent/cubed.toml: cannot open the configuration file: No such file");
    EXPECT_EQ(e.file(), path);
  }
  std::ostringstream out;
  EXPECT_EQ(check_config(path, out), kConfigErrorExitStatus);
  EXPECT_CONTAINS(out.str(), "/nonexistent/cubed.toml");
}

TEST(Errors, CheckConfigReportsAFileOnDisk) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "cubed_config_test.toml";
  std::ofstream(path) << kMinimal << "[geometry]\nr1_m = 2\n";
  std::ostringstream out;
  EXPECT_EQ(check_config(path.string(), out), kConfigErrorExitStatus);
  EXPECT_CONTAINS(out.str(), path.string() + ":6:1: geometry.r1_m = 2: expected a number of metres in (0, 1]");
  std::filesystem::remove(path);
}

TEST(Errors, RequiredKeys) {
  EXPECT_CONTAINS(error_of("[data_ready]\nkind = \"timer\"\n"), "bus.kind: missing; this key is required");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"gpio\"\nline = 4\n"),
                  "test.toml:3:1: data_ready.chip: missing; this key is required");
}

// The loader and the estimator's own check() go by one list (estimator/param_table.hpp): a
// value just past each key's upper bound is refused by both, each naming section.key.
TEST(Errors, LoaderAndCheckRefuseTheSameValues) {
  int keys = 0;
  const estimator::Params defaults;
  estimator::for_each_param(defaults, [&](const char* section, const char* key, const auto& field,
                                                     const estimator::Range& r, const char*) {
    ++keys;
    const std::string name = std::string(section) + "." + key;
    const double bad = r.hi + std::max(1.0, r.hi);  // past the upper bound, and a whole number
    std::ostringstream text;
    text << kMinimal << "[" << section << "]\n" << key << " = " << bad << "\n";
    const std::string loader = error_of(text.str());
    EXPECT_CONTAINS(loader, name + " = ");  // its value refused, not the key unknown
    EXPECT_EQ(loader.find("unknown key"), std::string::npos) << loader;

    estimator::Params p;
    estimator::for_each_param(p, [&](const char*, const char* k, auto& f, const estimator::Range&, const char*) {
      if (std::string(k) == key) f = static_cast<std::remove_reference_t<decltype(f)>>(bad);
    });
    EXPECT_CONTAINS(estimator::check(p), name + ": expected");
    (void)field;
  });
  EXPECT_GE(keys, 20) << "the table lists fewer keys than the estimator has";
}

// The simulator's tables likewise (sim/plant_params.hpp, sim/sensor_model_params.hpp): past each
// key's upper bound, the loader and the simulator's validate() both refuse it, naming it in
// full. (Before the tables, the two copies disagreed: the loader refused a gravity of 0 that
// validate() allowed, took any clock_phase in [-1, 0) and did not check r1 < r2.)
TEST(Errors, TheSimulatorsLoaderAndValidateRefuseTheSameValues) {
  int keys = 0;
  auto both_refuse = [&](const std::string& section, const std::string& key, double bad, auto&& set,
                         auto&& validate) {
    ++keys;
    const std::string name = section + "." + key;
    std::ostringstream text;
    text << kMinimal << "[" << section << "]\n" << key << " = " << bad << "\n";
    const std::string loader = error_of(text.str());
    EXPECT_CONTAINS(loader, name + " = ");
    EXPECT_EQ(loader.find("unknown key"), std::string::npos) << loader;
    try {
      set(bad);
      validate();
      ADD_FAILURE() << name << " = " << bad << " passed validate()";
    } catch (const std::invalid_argument& e) {
      EXPECT_CONTAINS(std::string(e.what()), name + " = ");
    }
  };
  // Every key of one table, set past its bound in a copy of `defaults`.
  auto every_key = [&](const char* section, const auto& defaults, auto for_each) {
    for_each(defaults, [&](const char* key, double, const NumberRange& r, const char*) {
      auto p = defaults;
      both_refuse(section, key, r.hi + std::max(1.0, r.hi),
                  [&](double v) {
                    for_each(p, [&](const char* k, auto& f, const NumberRange&, const char*) {
                      if (std::string(k) == key) f = v;
                    });
                  },
                  [&] { sim::validate(p); });
    });
  };
  every_key("sim.plant", sim::PlantParams{}, [](auto& p, auto&& visit) { sim::for_each_plant_param(p, visit); });
  every_key("sim.sensors", sim::SensorModelParams{},
            [](auto& p, auto&& visit) { sim::for_each_sensor_param(p, visit); });
  sim::SensorModelParams p;
  both_refuse("sim.sensors", "clock_phase", -0.5, [&](double v) { p.clock_phase = v; }, [&] { sim::validate(p); });
  sim::SensorModelParams q;
  both_refuse("sim.sensors.chip2", "radius_m", 0.04, [&](double v) { q.chips[1].radius_m = v; },
              [&] { sim::validate(q); });
  EXPECT_GE(keys, 25) << "the tables list fewer keys than the simulator has";
  // 0 is a valid gravity in both (tests that isolate the internal torques).
  EXPECT_NO_THROW((void)sim::read_sim_config(parse_config(kMinimal + "[sim.plant]\ngravity_m_s2 = 0\n", "t")));
}

// A fixed deadline below what the burst needs at the configured clock is told (check-config, the
// start-up log); "auto" (the default) is learnt from the measured burst and needs no advice.
TEST(DeadlineAdvice, AFixedDeadlineBelowTheBurstIsToldWithTheBurstsFigures) {
  const Config by_default = parse_config(kMinimal, "t");
  EXPECT_TRUE(by_default.service.deadline_auto);
  EXPECT_EQ(deadline_advice(by_default), "");
  EXPECT_TRUE(parse_config(kMinimal + "[service]\ndeadline_ms = \"auto\"\n", "t").service.deadline_auto);
  const Config tight = parse_config(kMinimal + "[service]\ndeadline_ms = 1.0\n", "t");
  EXPECT_FALSE(tight.service.deadline_auto);
  const BurstNeed need = burst_need(tight);
  EXPECT_EQ(need.transfers, 4u) << "the Pi's adapter (bcm2835, the fake's default): one transfer per die";
  EXPECT_EQ(need.wire_ns, 930'000);
  EXPECT_EQ(need.overhead_ns, 200'000);
  EXPECT_EQ(deadline_advice(tight),
            "[service] deadline_ms = 1 is below the 1.13 ms the burst needs at 400 kHz (4 transfers: 0.930 ms on the wire "
            "and 50 µs a transfer): every cycle will count as a deadline miss; set deadline_ms = \"auto\" (the measured "
            "burst) or at least 1.38");
  EXPECT_EQ(deadline_advice(parse_config(kMinimal + "[service]\ndeadline_ms = 1.5\n", "t")), "");
  // A slower clock needs more: 1.5 ms is short of 100 kHz's burst.
  const Config slow = parse_config(kMinimal + "[service]\ndeadline_ms = 1.5\n[lsm9ds0]\nbus_clock_hz = 100000\n", "t");
  EXPECT_CONTAINS(deadline_advice(slow), "below the 3.92 ms the burst needs at 100 kHz");
  // One transfer where the adapter takes the whole burst; the real bus uses the plan's estimate.
  EXPECT_EQ(burst_need(parse_config("[bus]\nkind = \"fake\"\ncontroller = \"generic\"\n[data_ready]\nkind = \"timer\"\n", "t"))
                .transfers,
            1u);
  const Config real = parse_config(
      "[bus]\nkind = \"linux\"\n[data_ready]\nkind = \"gpio\"\nchip = \"gpiochip0\"\nline = 17\n"
      "[service]\ndeadline_ms = 1.0\n", "t");
  EXPECT_CONTAINS(deadline_advice(real), "50 µs a transfer, the bus plan's estimate for a Pi 4");
  // check-config prints it.
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("deadline_advice." + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << kMinimal << "[service]\ndeadline_ms = 1.0\n";
  std::ostringstream out;
  EXPECT_EQ(check_config(path.string(), out), 0);
  EXPECT_CONTAINS(out.str(), "  warning: [service] deadline_ms = 1 is below the 1.13 ms");
  std::filesystem::remove(path);
}

TEST(Errors, InconsistentValues) {
  EXPECT_CONTAINS(error_of(kMinimal + "[service]\nperiod_ms = 5\ndeadline_ms = 6\n"),
                  "test.toml:7:1: service.deadline_ms = 6: expected \"auto\" or a number of milliseconds in (0, period_ms = 5]");
  EXPECT_CONTAINS(error_of(kMinimal + "[service]\ndeadline_ms = \"soon\"\n"),
                  "test.toml:6:1: service.deadline_ms = \"soon\": expected \"auto\" or a number of milliseconds in (0, period_ms = 5]");
  // Radii less than 1 mm apart: mu = 1 measures nothing. Either sensor may be the inner one.
  EXPECT_CONTAINS(error_of(kMinimal + "[geometry]\nr1_m = 0.1\nr2_m = 0.1005\n"), "test.toml:7:1: geometry.r2_m");
  EXPECT_DOUBLE_EQ(parse_config(kMinimal + "[geometry]\nr1_m = 0.12\nr2_m = 0.05\n", "t").estimator.r1_m, 0.12);
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"linux\"\nemulate_bus_time = true\n[data_ready]\nkind = \"timer\"\n"),
                  "test.toml:3:1: bus.emulate_bus_time: applies only to bus.kind = \"fake\"");
  EXPECT_CONTAINS(error_of(kMinimal + "chip = \"gpiochip0\"\n"),
                  "test.toml:5:1: data_ready.chip: applies only to data_ready.kind = \"gpio\"");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"gpio\"\nchip = \"gpiochip0\"\nline = 4\n"
                           "drop_fraction = 0.01\n"),
                  "test.toml:7:1: data_ready.drop_fraction: applies only to data_ready.kind = \"timer\"");
  EXPECT_CONTAINS(error_of(kMinimal + "timeout_periods = 1\n"),
                  "data_ready.timeout_periods = 1: expected a number of periods in (1, 2)");
  EXPECT_CONTAINS(error_of(kMinimal + "drop_fraction = 0.6\n"), "data_ready.drop_fraction = 0.6");
  // A gap of less than two periods would restart the filter on every lost edge.
  EXPECT_CONTAINS(error_of(kMinimal + "[estimator]\nmax_gap_s = 0.005\n"), "estimator.max_gap_s");
}

// The loop's clock is sensor 1's accelerometer's data-ready at the 200 Hz the driver writes:
// any other period would read the chips out of step with their conversions and give the
// estimator a dt that is not the samples'.
TEST(Errors, APeriodTheChipsDoNotGiveIsRefusedNamingTheExpectedValue) {
  for (const char* period : {"1", "4.9", "10", "100", "2.5"}) {
    const std::string text = kMinimal + "[service]\nperiod_ms = " + period + "\n";
    EXPECT_EQ(error_of(text, "config/sim.toml"),
              std::string("config/sim.toml:6:1: service.period_ms = ") + period +
                  ": expected 5 (milliseconds): the loop's clock is sensor 1's accelerometer's data-ready, and "
                  "the driver sets that die to 200 Hz (lsm9ds0/config_table.hpp)");
  }
  EXPECT_DOUBLE_EQ(parse_config(kMinimal + "[service]\nperiod_ms = 5.0\n", "t").service.period_ms, 5.0);
  EXPECT_DOUBLE_EQ(parse_config(kMinimal, "t").service.period_ms, 5.0);
}

// The LSM9DS0's data-ready is a level: after a lost edge no edge comes until the poll reads
// the data. A poll 2 or more periods after the last edge loses a sample for each lost edge,
// and at 20 periods leaves cube-balancer (off after 5 silent periods) without samples long
// enough to stop the motor of a cube whose estimator is alive.
TEST(Errors, APollTimeoutOfWholePeriodsIsRefused) {
  for (const char* periods : {"2", "5", "20", "100"}) {
    EXPECT_CONTAINS(error_of(kMinimal + "timeout_periods = " + periods + "\n"),
                    std::string("test.toml:5:1: data_ready.timeout_periods = ") + periods +
                        ": expected a number of periods in (1, 2)");
  }
  EXPECT_DOUBLE_EQ(parse_config(kMinimal + "timeout_periods = 1.9\n", "t").data_ready.timeout_periods, 1.9);
}

// A timer reads the real chips at its own instants, out of step with their conversions: it is
// the simulated cube's data-ready only. No shipped config or test runs the real bus on one.
TEST(Errors, ATimerDataReadyOnTheRealBusIsRefusedNamingBothKeys) {
  const std::string e = error_of("[bus]\nkind = \"linux\"\n[data_ready]\nkind = \"timer\"\n");
  EXPECT_CONTAINS(e, "test.toml:4:1: data_ready.kind = \"timer\": expected \"gpio\" with bus.kind = \"linux\"");
  EXPECT_CONTAINS(e, "bus.kind = \"fake\"");
  // With the timer's own fault injection set too, the kind is what is refused.
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"linux\"\n[data_ready]\nkind = \"timer\"\ndrop_every_nth = 7\n"),
                  "data_ready.kind = \"timer\": expected \"gpio\"");
  EXPECT_EQ(parse_config(kMinimal, "t").data_ready.kind, DataReadyParams::Kind::timer);
}

TEST(Errors, TheDelayedEdgeInjectionIsTheTimersAndItsDelayUnderAPeriod) {
  const Config c = parse_config(kMinimal + "delay_every_nth = 9\ndelay_periods = 0.4\n", "t");
  EXPECT_EQ(c.data_ready.delay_every_nth, 9u);
  EXPECT_DOUBLE_EQ(c.data_ready.delay_periods, 0.4);
  EXPECT_CONTAINS(error_of(kMinimal + "delay_periods = 1\n"),
                  "data_ready.delay_periods = 1: expected a number of periods in (0, 1)");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"gpio\"\nchip = \"gpiochip0\"\nline = 4\n"
                           "delay_every_nth = 3\n"),
                  "test.toml:7:1: data_ready.delay_every_nth: applies only to data_ready.kind = \"timer\"");
}

TEST(Bus, TransferPlanTimeoutAndTheFakesAdapter) {
  const Config d = parse_config(kMinimal, "t");
  EXPECT_EQ(d.lsm9ds0.transfer_plan, hw::I2cPlanRequest::automatic);
  EXPECT_EQ(d.bus.timeout_ms, 10U);
  EXPECT_EQ(d.bus.controller, hw::I2cAdapterModel::bcm2835) << "the fake stands behind a Pi 4 by default";
  EXPECT_EQ(d.bus.transfer_overhead_us, 50U);
  const Config c = parse_config(
      "[bus]\nkind = \"fake\"\ncontroller = \"designware\"\ntransfer_plan = \"per_transaction\"\n"
      "timeout_ms = 20\ntransfer_overhead_us = 0\n[data_ready]\nkind = \"timer\"\n",
      "t");
  EXPECT_EQ(c.bus.controller, hw::I2cAdapterModel::designware);
  EXPECT_EQ(c.lsm9ds0.transfer_plan, hw::I2cPlanRequest::per_transaction);
  EXPECT_EQ(c.bus.timeout_ms, 20U);
  EXPECT_EQ(c.bus.transfer_overhead_us, 0U);
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"fake\"\ncontroller = \"rp1\"\n[data_ready]\nkind = \"timer\"\n"),
                  "test.toml:3:1: bus.controller = \"rp1\": expected \"bcm2835\" or \"designware\" or \"generic\"");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"linux\"\ncontroller = \"bcm2835\"\n[data_ready]\nkind = \"timer\"\n"),
                  "test.toml:3:1: bus.controller: applies only to bus.kind = \"fake\"");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"fake\"\ntimeout_ms = 15\n[data_ready]\nkind = \"timer\"\n"),
                  "test.toml:3:1: bus.timeout_ms = 15: expected a multiple of 10 ms in [10, 1000] (I2C_TIMEOUT "
                  "counts in units of 10 ms)");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"fake\"\ntimeout_ms = 5\n[data_ready]\nkind = \"timer\"\n"),
                  "bus.timeout_ms = 5: expected an integer number of milliseconds in [10, 1000]");
  EXPECT_CONTAINS(error_of("[bus]\nkind = \"fake\"\ntransfer_plan = \"one\"\n[data_ready]\nkind = \"timer\"\n"),
                  "bus.transfer_plan = \"one\": expected \"auto\" or \"combined\" or \"per_transaction\"");
}

TEST(Addresses, OnlySevenBitNonReservedAddressesAreAccepted) {
  auto with = [](const std::string& value) {
    return "[bus]\nkind = \"fake\"\n[bus.sensor2]\ngyro_address = " + value + "\n[data_ready]\nkind = \"timer\"\n";
  };
  for (const char* bad : {"0x07", "0x78", "0x80", "0x16B", "-1"})
    EXPECT_CONTAINS(error_of(with(bad)), "test.toml:4:1: bus.sensor2.gyro_address = ");
  EXPECT_CONTAINS(error_of(with("0x80")), "= 0x80: expected a 7-bit I2C address in [0x08, 0x77]");
  EXPECT_CONTAINS(error_of(with("\"0x6B\"")), "= \"0x6B\": expected a 7-bit I2C address");
  EXPECT_EQ(parse_config(with("0x08"), "t").lsm9ds0.sensors[1].gyro_address, 0x08);
  EXPECT_EQ(parse_config(with("0x77"), "t").lsm9ds0.sensors[1].gyro_address, 0x77);
}

TEST(Calibration, SignsScalesAndArrayShapes) {
  const std::string head = kMinimal + "[calibration.sensor2.gyro]\n";
  EXPECT_CONTAINS(error_of(head + "sign = [1, 0.5, 1]\n"),
                  "test.toml:6:1: calibration.sensor2.gyro.sign = [ 1, 0.5, 1 ]: expected an array of 3 signs");
  EXPECT_CONTAINS(error_of(head + "scale = [1, 3, 1]\n"), "calibration.sensor2.gyro.scale");
  EXPECT_CONTAINS(error_of(head + "offset = [0, 0]\n"), "expected an array of 3 numbers of rad/s");
  const Config c = parse_config(head + "sign = [1, -1, 1]\nscale = [1.02, 0.98, 1]\noffset = [0, 0, 0.0084]\n", "t");
  EXPECT_EQ(c.calibration.sensor[1].gyro.axis[1].sign, -1.0);
  EXPECT_DOUBLE_EQ(c.calibration.sensor[1].gyro.axis[0].scale, 1.02);
  EXPECT_DOUBLE_EQ(c.calibration.sensor[1].gyro.axis[2].offset, 0.0084);
  EXPECT_EQ(c.calibration.sensor[0].gyro.axis[1].sign, 1.0);  // the other sensor untouched
}

// The baseline mode's old name is refused with the new one, not taken for something else.
TEST(Estimator, ModeBaselineAndTheOldNameRefusedNamingTheNewOne) {
  EXPECT_EQ(parse_config(kMinimal + "[estimator]\nmode = \"baseline\"\n", "test.toml").estimator.mode,
            estimator::Mode::baseline);
  const std::string e = error_of(kMinimal + "[estimator]\nmode = \"seed\"\n");
  EXPECT_CONTAINS(e, "test.toml:6:1: estimator.mode = \"seed\": renamed: expected \"baseline\"");
}

// --- Drop-ins: <main>.d/*.toml after the main file, in byte order of the names, merged. ---

// A main file and its .d directory in a fresh temporary directory, removed afterwards.
class DropIns : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("cubed_dropin_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    main_ = (dir_ / "cubed.toml").string();
    write(main_, kMinimal + "[service]\nperiod_ms = 5\ndeadline_ms = 1.5\npriority = 80\n");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Writes a drop-in NAME into cubed.toml.d/ (created if needed); returns its path.
  std::string dropin(const std::string& name, const std::string& text) {
    std::filesystem::create_directories(main_ + ".d");
    const std::string path = main_ + ".d/" + name;
    write(path, text);
    return path;
  }
  static void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
  std::string error_of_main() {
    try {
      load_config(main_);
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "loaded without error: " << main_;
    return {};
  }

  std::filesystem::path dir_;
  std::string main_;
};

TEST_F(DropIns, NoDirectoryIsJustTheMainFile) {
  const Config c = load_config(main_);
  EXPECT_EQ(c.files, std::vector<std::string>{main_});
  EXPECT_EQ(c.service.period_ms, 5.0);
}

TEST_F(DropIns, LaterFilesOverrideEarlierKeysInByteOrderOfTheNames) {
  const std::string b = dropin("20-b.toml", "[service]\ndeadline_ms = 2\n");
  const std::string a = dropin("10-a.toml", "[service]\ndeadline_ms = 1.5\npriority = 70\n");
  // Bytes, not a locale's collation: "B" (0x42) sorts before "b" (0x62).
  const std::string upper = dropin("20-B.toml", "[service]\ndeadline_ms = 3\npriority = 60\n");
  const Config c = load_config(main_);
  EXPECT_EQ(c.files, (std::vector<std::string>{main_, a, upper, b}));
  EXPECT_EQ(c.service.deadline_ms, 2.0);  // 20-b.toml last
  EXPECT_EQ(c.service.priority, 60);      // 20-B.toml over 10-a.toml over the main file
  EXPECT_EQ(c.service.period_ms, 5.0);    // only the main file sets it
}

TEST_F(DropIns, TablesMergeKeyByKeyAndArraysAreReplacedWhole) {
  write(main_, kMinimal +
                   "[estimator.model]\ninertia_kg_m2 = 0.01\nmass_distance_kg_m = 0.15\n"
                   "[calibration.sensor1.accel]\nsign = [-1, -1, 1]\nscale = [1.0, 1.0, 1.0]\n");
  dropin("50-calibration.toml", "[calibration.sensor1.accel]\nscale = [1.01, 0.99, 1.0]\n");
  dropin("60-model.toml", "[estimator.model]\ninertia_kg_m2 = 0.02\n");
  const Config c = load_config(main_);
  EXPECT_EQ(c.estimator.model.inertia_kg_m2, 0.02);
  EXPECT_EQ(c.estimator.model.mass_distance_kg_m, 0.15);  // kept from the main file
  const auto& accel = c.calibration.sensor[0].accel.axis;
  EXPECT_EQ(accel[0].sign, -1.0);  // the main file's sign, beside the drop-in's scale
  EXPECT_EQ(accel[0].scale, 1.01);
  EXPECT_EQ(accel[1].scale, 0.99);
}

TEST_F(DropIns, ASyntaxErrorNamesTheDropInAndItsLine) {
  const std::string bad = dropin("30-bad.toml", "# comment\n[service\npriority = 70\n");
  const std::string e = error_of_main();
  EXPECT_EQ(e.rfind(bad + ":2:", 0), 0U) << e;
  EXPECT_CONTAINS(e, "TOML syntax error");
}

TEST_F(DropIns, AnUnknownKeyOrABadValueNamesTheDropInThatSetIt) {
  const std::string typo = dropin("40-typo.toml", "\n[service]\nperiodms = 5\n");
  EXPECT_CONTAINS(error_of_main(), typo + ":3:1: service.periodms: unknown key");
  std::filesystem::remove(typo);
  const std::string table = dropin("40-table.toml", "[servce]\nperiod_ms = 5\n");
  EXPECT_CONTAINS(error_of_main(), table + ":1:2: servce: unknown key");
  std::filesystem::remove(table);
  // Overriding a key the main file sets: the drop-in's line, not the main file's.
  const std::string range = dropin("40-range.toml", "[service]\n\npriority = 100\n");
  EXPECT_CONTAINS(error_of_main(), range + ":3:1: service.priority = 100: expected an integer");
  std::filesystem::remove(range);
  // In a table the main file does not have, even one only implied by a header.
  const std::string sensor3 = dropin("50-cal.toml", "[calibration.sensor3.accel]\nsign = [1, 1, 1]\n");
  EXPECT_CONTAINS(error_of_main(), sensor3 + ":1:14: calibration.sensor3: unknown key");
  std::filesystem::remove(sensor3);
  const std::string mode = dropin("70-mode.toml", "[estimator]\nmode = \"seed\"\n");
  EXPECT_CONTAINS(error_of_main(), mode + ":2:1: estimator.mode = \"seed\": renamed: expected \"baseline\"");
}

TEST_F(DropIns, OnlyNamesEndingInTomlAreRead) {
  for (const char* name : {"50-calibration.toml.dpkg-old", "50-calibration.toml.dpkg-dist", "60-model.toml~",
                           "README", "70-mode.toml.swp", "toml"})
    dropin(name, "this is [not TOML\n");
  const Config c = load_config(main_);
  EXPECT_EQ(c.files, std::vector<std::string>{main_});
}

TEST_F(DropIns, WhatIsNotAFileIsRefusedByName) {
  std::filesystem::create_directories(main_ + ".d/90-dir.toml");
  EXPECT_CONTAINS(error_of_main(), main_ + ".d/90-dir.toml: the configuration is a directory");
  std::filesystem::remove_all(main_ + ".d");
  write(main_ + ".d", "not a directory\n");
  EXPECT_CONTAINS(error_of_main(), main_ + ".d: expected a directory of drop-in *.toml files");
  std::filesystem::remove(main_ + ".d");
  dropin("80-big.toml", std::string(kMaxConfigBytes + 1, '#'));
  EXPECT_CONTAINS(error_of_main(), main_ + ".d/80-big.toml: the configuration file is");
}

TEST_F(DropIns, CheckConfigListsTheFilesItRead) {
  std::ostringstream none;
  EXPECT_EQ(check_config(main_, none), 0);
  EXPECT_EQ(none.str(), main_ + ": ok\n  read " + main_ + "\n  (no drop-ins: no *.toml in " + main_ + ".d/)\n");
  const std::string cal = dropin("50-calibration.toml", "[calibration.sensor1.gyro]\noffset = [0.0, 0.0, 0.01]\n");
  std::ostringstream one;
  EXPECT_EQ(check_config(main_, one), 0);
  EXPECT_EQ(one.str(), main_ + ": ok\n  read " + main_ + "\n  read " + cal + "\n");
}

// cubecal fit --out / cubeid fit --out: a file is replaced whole (no temporary left beside
// it), a device such as /dev/null is written through and stays what it is.
TEST_F(DropIns, OutputFilesAreReplacedWholeAndDevicesWrittenThrough) {
  const std::string out = (dir_ / "table.toml").string();
  write_output_file(out, "a = 1\n");
  write_output_file(out, "b = 2\n");
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "b = 2\n");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 2) << "cubed.toml and table.toml only: a temporary was left behind";

  write_output_file("/dev/null", "c = 3\n");
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/null")) << "/dev/null replaced by a file";
  try {
    write_output_file((dir_ / "no" / "such" / "dir.toml").string(), "d = 4\n");
    ADD_FAILURE() << "wrote into a directory that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_CONTAINS(e.what(), (dir_ / "no" / "such" / "dir.toml").string());
  }
}

}  // namespace
}  // namespace cubed::config
