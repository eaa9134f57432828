#include "hw/i2c_adapter_model.hpp"

#include <cerrno>

namespace cubed::hw {
namespace {

// drivers/i2c/i2c-dev.c, i2cdev_ioctl_rdwr: I2C_RDWR_IOCTL_MAX_MSGS and the per-message limit.
constexpr std::size_t kMaxMessages = 42;
constexpr uint16_t kMaxMessageBytes = 8192;

bool is_read(const I2cMessage& m) noexcept { return (m.flags & I2cMessage::kRead) != 0; }

}  // namespace

const char* to_string(I2cAdapterModel model) noexcept {
  switch (model) {
    case I2cAdapterModel::generic: return "generic";
    case I2cAdapterModel::bcm2835: return "bcm2835";
    case I2cAdapterModel::designware: return "designware";
  }
  return "?";
}

const char* kernel_adapter_name(I2cAdapterModel model) noexcept {
  switch (model) {
    // i2c-gpio names its adapter after the platform device.
    case I2cAdapterModel::generic: return "i2c-gpio";
    // i2c-bcm2835.c probe: "bcm2835 (%s)" with the device-tree node; i2c1 on a Pi 4.
    case I2cAdapterModel::bcm2835: return "bcm2835 (i2c@7e804000)";
    // i2c-designware-master.c, i2c_dw_probe_master.
    case I2cAdapterModel::designware: return "Synopsys DesignWare I2C adapter";
  }
  return "?";
}

int nack_error(I2cAdapterModel model) noexcept {
  // i2c-algo-bit.c bit_doAddress: -ENXIO. i2c-bcm2835.c: BCM2835_I2C_S_ERR -> -EREMOTEIO.
  // i2c-designware-common.c i2c_dw_handle_tx_abort: DW_IC_TX_ABRT_NOACK -> -EREMOTEIO.
  return model == I2cAdapterModel::generic ? -ENXIO : -EREMOTEIO;
}

I2cTransferVerdict judge_transfer(I2cAdapterModel model, std::span<const I2cMessage> messages) noexcept {
  I2cTransferVerdict v;
  if (messages.empty() || messages.size() > kMaxMessages) {
    v.error = -EINVAL;
    v.reason = "i2c-dev: 1 to 42 messages per I2C_RDWR";
    return v;
  }
  for (const I2cMessage& m : messages) {
    if (m.len > kMaxMessageBytes) {
      v.error = -EINVAL;
      v.reason = "i2c-dev: a message of more than 8192 bytes";
      return v;
    }
  }
  switch (model) {
    case I2cAdapterModel::generic:
      break;
    case I2cAdapterModel::bcm2835:
      // bcm2835_i2c_xfer checks every message but the last before starting the controller.
      for (std::size_t i = 0; i + 1 < messages.size(); ++i) {
        if (is_read(messages[i])) {
          v.error = -EOPNOTSUPP;
          v.reason = "i2c-bcm2835: only one read message supported, has to be last";
          return v;
        }
      }
      break;
    case I2cAdapterModel::designware:
      // i2c_dw_xfer_msg queues messages in order and stops at the first other address.
      for (std::size_t i = 1; i < messages.size(); ++i) {
        if (messages[i].addr != messages[0].addr) {
          v.error = -EINVAL;
          v.messages_run = i;
          v.reason = "i2c-designware: invalid target address";
          return v;
        }
      }
      break;
  }
  v.messages_run = messages.size();
  return v;
}

const char* to_string(CoreClockScaling scaling) noexcept {
  switch (scaling) {
    case CoreClockScaling::none: return "none";
    case CoreClockScaling::pi3: return "pi3";
    case CoreClockScaling::pi4: return "pi4";
  }
  return "?";
}

double scl_fraction(CoreClockScaling scaling, int64_t since_first_ns) noexcept {
  switch (scaling) {
    case CoreClockScaling::none: return 1.0;
    case CoreClockScaling::pi3: return 250.0 / 400.0;
    case CoreClockScaling::pi4: return since_first_ns < 2'000'000'000 ? 1.0 : 0.5;
  }
  return 1.0;
}

}  // namespace cubed::hw
