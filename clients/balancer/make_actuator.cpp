#include "make_actuator.hpp"

#include "hardware_actuator.hpp"
#include "sim_actuator.hpp"

namespace cubed::balancer {

std::unique_ptr<Actuator> make_actuator(const BalancerConfig& config, int64_t period_ns) {
  if (config.actuator == BalancerConfig::ActuatorKind::hardware) return open_hardware_actuator(config, period_ns);
  return std::make_unique<SimActuator>(config.command_channel(), config.motor_channel(), period_ns);
}

}  // namespace cubed::balancer
