#include "config/timing_advice.hpp"

#include <fmt/format.h>

#include "lsm9ds0/driver.hpp"

namespace cubed::config {

BurstNeed burst_need(const Config& config) {
  const bool fake = config.bus.kind == BusParams::Kind::fake;
  // The plan start-up will choose: "auto" ends in per_transaction on a Pi's adapters, and on
  // the fake bus wherever its controller is one of them.
  const bool combined = config.lsm9ds0.transfer_plan == hw::I2cPlanRequest::combined ||
                        (fake && config.lsm9ds0.transfer_plan == hw::I2cPlanRequest::automatic &&
                         config.bus.controller == hw::I2cAdapterModel::generic);
  const hw::I2cTransferPlan plan = combined ? hw::I2cTransferPlan::combined : hw::I2cTransferPlan::per_transaction;
  BurstNeed need;
  need.transfers = combined ? 1 : static_cast<uint32_t>(lsm9ds0::Lsm9ds0Pair::kDies);
  need.wire_ns = hw::i2c_wire_time_ns(lsm9ds0::Lsm9ds0Pair::cycle_wire_count(plan), config.lsm9ds0.bus_clock_hz);
  const int64_t per_transfer =
      fake ? int64_t{config.bus.transfer_overhead_us} * 1000 : kEstimatedTransferOverheadNs;
  need.overhead_ns = need.transfers * per_transfer;
  return need;
}

std::string deadline_advice(const Config& config) {
  if (config.service.deadline_auto) return {};
  const BurstNeed need = burst_need(config);
  if (config.service.deadline_ns() >= need.total_ns()) return {};
  return fmt::format(
      "[service] deadline_ms = {} is below the {:.2f} ms the burst needs at {} kHz ({} transfer{}: {:.3f} ms on "
      "the wire and {} µs a transfer{}): every cycle will count as a deadline miss; set deadline_ms = \"auto\" "
      "(the measured burst) or at least {:.2f}",
      config.service.deadline_ms, static_cast<double>(need.total_ns()) * 1e-6, config.lsm9ds0.bus_clock_hz / 1000,
      need.transfers, need.transfers == 1 ? "" : "s", static_cast<double>(need.wire_ns) * 1e-6,
      need.overhead_ns / need.transfers / 1000,
      config.bus.kind == BusParams::Kind::fake ? "" : ", the bus plan's estimate for a Pi 4",
      static_cast<double>(need.total_ns()) * 1e-6 + 0.25);
}

}  // namespace cubed::config
