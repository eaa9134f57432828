// motor driver → estimator: what one cycle knows of the wheel speed and the applied torque, and
// the estimator's DriveInput from it. Shared by the service loop (the MotorReport channel) and the
// replay (a log's drive columns), so a recording replays exactly as the service judged it.
#pragma once

#include <cstdint>

#include <cubed/shm/motor_messages.hpp>

#include "estimator/model_mode.hpp"

namespace cubed::pipeline {

struct Drive {
  bool fresh = false;             // a report current for this edge
  bool brake = false;             // the driver reported the wheel brake holding
  double wheel_speed_rad_s = 0;   // ψ̇, wheel relative to the body
  double motor_torque_nm = 0;     // T_M applied over the interval that ended at the edge
};

// A report read at now_ns is current for the edge at edge_time_ns if it was measured at most
// 2 periods before the edge (a real driver reports when the controller applied its command,
// ~1 ms after the previous sample) and not more than 1 period after now_ns (the simulated
// driver reports during the burst, at the fake bus's wire time, which without bus-time
// emulation runs up to a burst ahead; later than that is a corrupt clock). Otherwise it is not
// fresh. A report with a non-finite value is not fresh either, and `last`'s values are kept.
[[nodiscard]] Drive drive_from_report(const shm::MotorReport& report, int64_t edge_time_ns, int64_t now_ns,
                                      int64_t period_ns, const Drive& last) noexcept;

// The model mode's input: valid when fresh. Under the brake too: the driver reports the motor's
// torque (0: a balancer never drives against its own brake), and the brake's torque between
// wheel and body, which nobody measures, enters the model as its unmodelled acceleration d, the
// way a tap does (model_mode.hpp). Invalid under the brake, the model mode was blind through
// the whole rise of a jump-up (the balancer brakes until the catch), so the balancer never saw
// the catch and the cube went over onto its other face.
[[nodiscard]] estimator::DriveInput drive_input(const Drive& drive) noexcept;

// shm::kDriveFresh, and shm::kBrakeHolding only from a fresh report, for the published State.
[[nodiscard]] uint32_t drive_status(const Drive& drive) noexcept;

}  // namespace cubed::pipeline
