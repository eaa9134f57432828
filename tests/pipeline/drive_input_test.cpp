// The motor driver's report → the estimator's drive input: when a report counts as current for
// an edge, and that the model mode never gets a drive it cannot use (stale, non-finite, brake).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <cubed/shm/layout.hpp>

#include "pipeline/drive_input.hpp"

namespace cubed::pipeline {
namespace {

constexpr int64_t kPeriod = 5'000'000;
constexpr int64_t kEdge = 1'000'000'000;

shm::MotorReport report_at(int64_t time_ns) {
  shm::MotorReport r{};
  r.seq = 42;
  r.time_ns = time_ns;
  r.wheel_speed_rad_s = 120.5;
  r.applied_torque_nm = -0.03;
  r.flags = shm::kReportMotorEnabled;
  return r;
}

TEST(DriveInput, AReportFromTheLastTwoPeriodsOrDuringTheBurstIsFresh) {
  const int64_t now = kEdge + 1'200'000;  // after the burst
  for (const int64_t t : {kEdge - 2 * kPeriod, kEdge - 4'000'000, kEdge, kEdge + 300'000, now, now + kPeriod}) {
    const Drive d = drive_from_report(report_at(t), kEdge, now, kPeriod, Drive{});
    EXPECT_TRUE(d.fresh) << "report at edge " << (t - kEdge) << " ns";
    EXPECT_EQ(d.wheel_speed_rad_s, 120.5);
    EXPECT_EQ(d.motor_torque_nm, -0.03);
    const estimator::DriveInput in = drive_input(d);
    EXPECT_TRUE(in.valid);
    EXPECT_EQ(in.wheel_speed_rad_s, 120.5);
    EXPECT_EQ(in.motor_torque_nm, -0.03);
    EXPECT_EQ(drive_status(d), uint32_t{shm::kDriveFresh});
  }
}

TEST(DriveInput, OldFutureUnsetOrNonFiniteReportsAreNotFreshButKeepTheLastValues) {
  const int64_t now = kEdge + 1'200'000;
  const Drive old = drive_from_report(report_at(kEdge - 2 * kPeriod - 1), kEdge, now, kPeriod, Drive{});
  EXPECT_FALSE(old.fresh);
  EXPECT_EQ(old.wheel_speed_rad_s, 120.5) << "last known value kept for the published State";
  EXPECT_FALSE(drive_input(old).valid);
  EXPECT_EQ(drive_status(old), 0u);

  EXPECT_FALSE(drive_from_report(report_at(now + kPeriod + 1), kEdge, now, kPeriod, Drive{}).fresh) << "from the future";

  shm::MotorReport never = report_at(kEdge);
  never.seq = 0;  // nothing published yet
  EXPECT_FALSE(drive_from_report(never, kEdge, now, kPeriod, Drive{}).fresh);

  shm::MotorReport nan = report_at(kEdge);
  nan.applied_torque_nm = std::numeric_limits<double>::quiet_NaN();
  const Drive last{true, false, 99.0, 0.125};
  const Drive bad = drive_from_report(nan, kEdge, now, kPeriod, last);
  EXPECT_FALSE(bad.fresh);
  EXPECT_FALSE(drive_input(bad).valid);
  EXPECT_EQ(bad.motor_torque_nm, 0.125) << "a NaN never reaches the State: the last known value stays";
  EXPECT_EQ(bad.wheel_speed_rad_s, 99.0);

  // A report that stopped coming while the brake held: the State no longer claims the brake.
  shm::MotorReport braked_long_ago = report_at(kEdge - 3 * kPeriod);
  braked_long_ago.flags = shm::kReportBrakeOn;
  const Drive gone = drive_from_report(braked_long_ago, kEdge, now, kPeriod, Drive{});
  EXPECT_TRUE(gone.brake);
  EXPECT_EQ(drive_status(gone), 0u) << "neither M nor H from a stale report";
}

TEST(DriveInput, UnderTheBrakeTheModelGetsTheMotorsZeroTorqueAndTheStateSaysBrake) {
  shm::MotorReport braking = report_at(kEdge);
  braking.flags = shm::kReportBrakeOn;
  braking.applied_torque_nm = 0.0;
  const Drive d = drive_from_report(braking, kEdge, kEdge + 1'000'000, kPeriod, Drive{});
  EXPECT_TRUE(d.fresh);
  EXPECT_TRUE(d.brake);
  const estimator::DriveInput in = drive_input(d);
  EXPECT_TRUE(in.valid) << "the brake's torque is the model's disturbance, as a tap's";
  EXPECT_EQ(in.motor_torque_nm, 0.0);
  EXPECT_EQ(drive_status(d), uint32_t{shm::kDriveFresh | shm::kBrakeHolding});
}

}  // namespace
}  // namespace cubed::pipeline
