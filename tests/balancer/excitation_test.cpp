// The identification experiment's logic (excitation.hpp) on a synthetic clock: the phase
// schedule and its timing, the step signs' balance, when a fall may start and how it ends, that
// the mode machine's safety checks still apply and that a fault or a stop ends it; and the
// [identify] table's validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "balancer_config.hpp"
#include "config/config_error.hpp"
#include "excitation.hpp"
#include "mode_machine.hpp"

namespace cubed::test {
namespace {

using balancer::Excitation;
using balancer::ExcitationEnd;
using balancer::ExcitationPhase;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int64_t kPeriod = 5'000'000;
constexpr int64_t kT0 = 10'000'000'000;  // past 2^32 ns: no 32-bit time arithmetic hides
constexpr int64_t ms(int64_t v) { return v * 1'000'000; }

// Cycles at the period from `from` (inclusive) to `to` (exclusive) at a fixed state.
template <class F>
void cycles(Excitation& e, int64_t from, int64_t to, double phi, double phi_dot, F each) {
  for (int64_t t = from; t < to; t += kPeriod) each(t, e.step(t, phi, phi_dot));
}

TEST(Excitation, IsOffUntilArmedAndBeginsWithASettle) {
  Excitation e{balancer::Identify{}};
  const balancer::ExcitationCommand none = e.step(kT0, 0.0, 0.0);
  EXPECT_EQ(e.phase(), ExcitationPhase::off);
  EXPECT_FALSE(none.zero_torque);
  EXPECT_EQ(none.add_nm, 0.0);
  e.arm();
  e.step(kT0, 0.0, 0.0);
  EXPECT_EQ(e.phase(), ExcitationPhase::settle);
  EXPECT_EQ(e.started_ns(), kT0);
}

TEST(Excitation, ScheduleSettleStepsSettleFallSettleSteps) {
  const balancer::Identify cfg{};  // settle 1 s, 10 steps of 0.25 s, fall to 4°, at most 1 s
  Excitation e{cfg};
  e.arm();
  // Settle: nothing added for settle_s.
  cycles(e, kT0, kT0 + ms(1000), 0.0, 0.0, [&](int64_t t, balancer::ExcitationCommand c) {
    ASSERT_EQ(e.phase(), ExcitationPhase::settle) << (t - kT0) * 1e-6 << " ms";
    ASSERT_FALSE(c.zero_torque);
    ASSERT_EQ(c.add_nm, 0.0);
  });
  // Steps: ±step_nm from the first cycle after settle_s, a new sign exactly every 250 ms.
  double sum_nm = 0;
  int n = 0;
  cycles(e, kT0 + ms(1000), kT0 + ms(3500), 0.0, 0.0, [&](int64_t t, balancer::ExcitationCommand c) {
    ASSERT_EQ(e.phase(), ExcitationPhase::steps) << (t - kT0) * 1e-6 << " ms";
    ASSERT_FALSE(c.zero_torque);
    const auto index = static_cast<uint64_t>((t - kT0 - ms(1000)) / ms(250));
    ASSERT_DOUBLE_EQ(c.add_nm, Excitation::step_sign(index) * cfg.step_nm) << "step " << index;
    sum_nm += c.add_nm;
    ++n;
  });
  EXPECT_EQ(e.steps(), 10U);
  EXPECT_NEAR(sum_nm / n, 0.0, 1e-12) << "10 steps = 5 balanced pairs: no net torque";
  // Settle again, then (upright and still) the fall: motor on, exactly 0 N m.
  cycles(e, kT0 + ms(3500), kT0 + ms(4500), 0.0, 0.0, [&](int64_t, balancer::ExcitationCommand c) {
    ASSERT_EQ(e.phase(), ExcitationPhase::settle);
    ASSERT_EQ(c.add_nm, 0.0);
  });
  balancer::ExcitationCommand c = e.step(kT0 + ms(4500), 0.001, 0.0);
  EXPECT_EQ(e.phase(), ExcitationPhase::fall);
  EXPECT_TRUE(c.zero_torque);
  EXPECT_EQ(e.falls(), 1U);
  c = e.step(kT0 + ms(4600), 3.9 * kDeg, 0.8);
  EXPECT_TRUE(c.zero_torque) << "below fall_deg the fall goes on";
  c = e.step(kT0 + ms(4605), 4.05 * kDeg, 0.8);
  EXPECT_FALSE(c.zero_torque) << "at fall_deg the balancer catches it, from this very cycle";
  EXPECT_EQ(e.phase(), ExcitationPhase::settle);
  EXPECT_EQ(e.falls_timed_out(), 0U);
  // The next burst after settle_s continues the sign sequence (step 10, 11, ...).
  cycles(e, kT0 + ms(4610), kT0 + ms(5605), 0.0, 0.0, [&](int64_t, balancer::ExcitationCommand k) {
    ASSERT_EQ(e.phase(), ExcitationPhase::settle);
    ASSERT_EQ(k.add_nm, 0.0);
  });
  c = e.step(kT0 + ms(5605), 0.0, 0.0);
  EXPECT_EQ(e.phase(), ExcitationPhase::steps);
  EXPECT_DOUBLE_EQ(c.add_nm, Excitation::step_sign(10) * cfg.step_nm);
  EXPECT_EQ(e.steps(), 11U);
}

TEST(Excitation, StepSignsAreBalancedInPairsAndNotJustAlternating) {
  int sum = 0, max_run = 0, run = 0, plus_first = 0;
  double previous = 0;
  for (uint64_t i = 0; i < 10'000; ++i) {
    const double s = Excitation::step_sign(i);
    ASSERT_TRUE(s == 1.0 || s == -1.0);
    sum += static_cast<int>(s);
    if (i % 2 == 1) ASSERT_EQ(sum, 0) << "pair " << i / 2 << " is not +- or -+";
    else if (s > 0) ++plus_first;
    run = s == previous ? run + 1 : 1;
    max_run = std::max(max_run, run);
    previous = s;
  }
  EXPECT_EQ(max_run, 2) << "balanced pairs allow at most two equal signs in a row";
  // Pseudo-random, not a square wave: both orders occur, about equally often.
  EXPECT_GT(plus_first, 2300);
  EXPECT_LT(plus_first, 2700);
  EXPECT_EQ(Excitation::step_sign(7), Excitation::step_sign(7)) << "deterministic";
}

// Brings a fresh experiment to the settle before its first fall; returns that time.
int64_t to_settle_before_fall(Excitation& e) {
  e.arm();
  const int64_t end = kT0 + ms(3500);  // settle_s + steps_s: this cycle ends the burst
  cycles(e, kT0, end + kPeriod, 0.0, 0.0, [](int64_t, balancer::ExcitationCommand) {});
  EXPECT_EQ(e.phase(), ExcitationPhase::settle);
  return end;
}

TEST(Excitation, AFallStartsOnlyNearUprightAndSlow) {
  const balancer::Identify cfg{};  // below 0.5° and 0.1 rad/s
  Excitation e{cfg};
  int64_t t = to_settle_before_fall(e) + ms(1000);  // settle_s done
  for (const auto& [phi, phi_dot] : {std::pair{1.0 * kDeg, 0.0}, {-0.6 * kDeg, 0.0}, {0.0, 0.15}, {0.2 * kDeg, -0.2}}) {
    for (int i = 0; i < 400; ++i, t += kPeriod) {
      const balancer::ExcitationCommand c = e.step(t, phi, phi_dot);
      ASSERT_FALSE(c.zero_torque) << "fell from phi " << phi / kDeg << " deg, phi_dot " << phi_dot;
      ASSERT_EQ(e.phase(), ExcitationPhase::settle);
    }
  }
  EXPECT_EQ(e.falls(), 0U);
  EXPECT_TRUE(e.step(t, -0.4 * kDeg, 0.09).zero_torque);
  EXPECT_EQ(e.phase(), ExcitationPhase::fall);
}

TEST(Excitation, AFallEndsAtFallDegEitherWayOrAfterFallMax) {
  balancer::Identify cfg{};
  cfg.fall_deg = 6.0;
  cfg.fall_max_s = 0.8;
  Excitation e{cfg};
  int64_t t = to_settle_before_fall(e) + ms(1000);
  ASSERT_TRUE(e.step(t, 0.0, 0.0).zero_torque);
  EXPECT_TRUE(e.step(t += kPeriod, -5.95 * kDeg, -1.0).zero_torque);
  EXPECT_FALSE(e.step(t += kPeriod, -6.0 * kDeg, -1.0).zero_torque) << "falling backwards ends at -fall_deg too";
  EXPECT_EQ(e.phase(), ExcitationPhase::settle);

  // A fall that never gets there (from very near upright) ends after fall_max_s.
  Excitation slow{cfg};
  t = to_settle_before_fall(slow) + ms(1000);
  const int64_t fall_start = t;
  ASSERT_TRUE(slow.step(t, 0.0, 0.0).zero_torque);
  for (t += kPeriod; t < fall_start + ms(800); t += kPeriod) ASSERT_TRUE(slow.step(t, 0.3 * kDeg, 0.05).zero_torque);
  EXPECT_FALSE(slow.step(t, 0.3 * kDeg, 0.05).zero_torque) << "still falling after fall_max_s";
  EXPECT_EQ(slow.phase(), ExcitationPhase::settle);
  EXPECT_EQ(slow.falls_timed_out(), 1U);
}

TEST(Excitation, EndsAfterDurationAndThenAddsNothing) {
  balancer::Identify cfg{};
  cfg.duration_s = 2.0;  // inside the first burst of steps
  Excitation e{cfg};
  e.arm();
  cycles(e, kT0, kT0 + ms(2000), 0.0, 0.0, [](int64_t, balancer::ExcitationCommand) {});
  EXPECT_EQ(e.phase(), ExcitationPhase::steps);
  cycles(e, kT0 + ms(2000), kT0 + ms(10000), 0.0, 0.0, [&](int64_t, balancer::ExcitationCommand c) {
    ASSERT_EQ(e.phase(), ExcitationPhase::ended);
    ASSERT_FALSE(c.zero_torque);
    ASSERT_EQ(c.add_nm, 0.0);
  });
  EXPECT_EQ(e.ended_by(), ExcitationEnd::duration);

  cfg.duration_s = 0.0;  // until stopped
  Excitation forever{cfg};
  forever.arm();
  cycles(forever, kT0, kT0 + ms(120'000), 0.0, 0.0, [](int64_t, balancer::ExcitationCommand) {});
  EXPECT_NE(forever.phase(), ExcitationPhase::ended);
  EXPECT_GT(forever.falls(), 20U);
}

// ---- Inside the mode machine: the safety checks come first, a fault or a stop ends it.

class Machine : public ::testing::Test {
 protected:
  balancer::Observation at(int64_t t, double phi, double phi_dot = 0.0, bool fresh = true) const {
    balancer::Observation o;
    o.now_ns = t;
    o.period_ns = kPeriod;
    o.fresh = fresh;
    o.state.sample_seq = 1;
    o.state.edge_time_ns = o.state.publish_time_ns = t;
    o.state.phi = phi;
    o.state.phi_dot = phi_dot;
    o.state.status = shm::kValid;
    o.wheel = {true, 0.0, t};
    return o;
  }
  // Started upright (balance) with the experiment armed; runs to the first fall.
  int64_t to_fall() {
    m_.request_identification();
    int64_t t = kT0;
    (void)m_.step(at(t, 0.0), balancer::Request::start);
    EXPECT_EQ(m_.mode(), balancer::Mode::balance);
    for (; m_.excitation().phase() != ExcitationPhase::fall && t < kT0 + ms(10'000); t += kPeriod)
      (void)m_.step(at(t, 0.0), balancer::Request::none);
    EXPECT_EQ(m_.excitation().phase(), ExcitationPhase::fall);
    return t;
  }

  balancer::BalancerConfig cfg_{};
  balancer::ModeMachine m_{cfg_};
};

TEST_F(Machine, StepsRideOnTheLqrCommandAndAFallCommandsExactlyZeroWithTheMotorOn) {
  m_.request_identification();
  (void)m_.step(at(kT0, 0.0), balancer::Request::start);
  int64_t t = kT0 + ms(1000);  // settle_s later: the first step
  balancer::MotorOutput out = m_.step(at(t, 0.0), balancer::Request::none);
  ASSERT_EQ(m_.excitation().phase(), ExcitationPhase::steps);
  EXPECT_TRUE(out.motor_enabled);
  EXPECT_DOUBLE_EQ(out.torque_nm, Excitation::step_sign(0) * 0.04) << "LQR of the upright, still cube is 0";
  // A large LQR command plus a step stays within max_torque_nm.
  out = m_.step(at(t += kPeriod, 0.5 * kDeg, 2.0), balancer::Request::none);
  EXPECT_LE(std::abs(out.torque_nm), cfg_.limits.max_torque_nm);

  while (m_.excitation().phase() != ExcitationPhase::fall && t < kT0 + ms(10'000))
    (void)m_.step(at(t += kPeriod, 0.0), balancer::Request::none);
  ASSERT_EQ(m_.excitation().phase(), ExcitationPhase::fall);
  out = m_.step(at(t + kPeriod, 1.0 * kDeg, 0.5), balancer::Request::none);
  EXPECT_TRUE(out.motor_enabled);
  EXPECT_FALSE(out.brake);
  EXPECT_EQ(out.torque_nm, 0.0) << "T_M = 0 exactly, not the LQR's 0.2 N m";
}

TEST_F(Machine, SafetyChecksStillApplyDuringAFallAndAFaultEndsTheExperiment) {
  const int64_t t = to_fall();
  const balancer::MotorOutput out = m_.step(at(t, 1.0 * kDeg, 0.5, /*fresh=*/false), balancer::Request::none);
  EXPECT_FALSE(out.motor_enabled);
  EXPECT_EQ(m_.mode(), balancer::Mode::fault);
  EXPECT_EQ(m_.reason(), balancer::FaultReason::stale_state);
  EXPECT_EQ(m_.excitation().phase(), ExcitationPhase::ended);
  EXPECT_EQ(m_.excitation().ended_by(), ExcitationEnd::fault);
  // A new start balances, without the experiment: pure LQR, no steps, no falls, ever.
  (void)m_.step(at(t + kPeriod, 0.0), balancer::Request::start);
  ASSERT_EQ(m_.mode(), balancer::Mode::balance);
  for (int64_t k = t + 2 * kPeriod; k < t + ms(20'000); k += kPeriod) {
    const balancer::MotorOutput o = m_.step(at(k, 0.0), balancer::Request::none);
    ASSERT_EQ(o.torque_nm, 0.0);
    ASSERT_EQ(m_.excitation().phase(), ExcitationPhase::ended);
  }
}

TEST_F(Machine, TheTiltLimitStillFaultsMidFall) {
  const int64_t t = to_fall();
  (void)m_.step(at(t, (cfg_.limits.max_balance_phi_deg + 0.5) * kDeg, 3.0), balancer::Request::none);
  EXPECT_EQ(m_.mode(), balancer::Mode::fault);
  EXPECT_EQ(m_.reason(), balancer::FaultReason::tilt_limit);
  EXPECT_EQ(m_.excitation().ended_by(), ExcitationEnd::fault);
}

TEST_F(Machine, AStopEndsTheExperiment) {
  const int64_t t = to_fall();
  const balancer::MotorOutput out = m_.step(at(t, 0.5 * kDeg), balancer::Request::stop);
  EXPECT_FALSE(out.motor_enabled);
  EXPECT_EQ(m_.mode(), balancer::Mode::idle);
  EXPECT_EQ(m_.excitation().phase(), ExcitationPhase::ended);
  EXPECT_EQ(m_.excitation().ended_by(), ExcitationEnd::stopped);
}

TEST_F(Machine, ArmedWhileIdleItWaitsForBalance) {
  m_.request_identification();
  for (int64_t t = kT0; t < kT0 + ms(3000); t += kPeriod) (void)m_.step(at(t, 0.0), balancer::Request::none);
  EXPECT_EQ(m_.mode(), balancer::Mode::idle);
  EXPECT_EQ(m_.excitation().phase(), ExcitationPhase::off);
  EXPECT_TRUE(m_.excitation().armed());
  (void)m_.step(at(kT0 + ms(3000), 0.0), balancer::Request::start);
  EXPECT_EQ(m_.excitation().phase(), ExcitationPhase::settle);
  EXPECT_EQ(m_.excitation().started_ns(), kT0 + ms(3000));
}

// A refused start (neither on a face nor upright) faults before the experiment began: it stays
// armed and begins at the next balance, so the operator's next start still runs it. A stop
// before it began cancels it.
TEST_F(Machine, AFaultBeforeItBeganKeepsItArmedAStopCancelsIt) {
  m_.request_identification();
  (void)m_.step(at(kT0, 20.0 * kDeg, 0.0), balancer::Request::start);
  ASSERT_EQ(m_.mode(), balancer::Mode::fault);
  ASSERT_EQ(m_.reason(), balancer::FaultReason::start_refused);
  EXPECT_TRUE(m_.excitation().armed());
  EXPECT_EQ(m_.excitation().phase(), ExcitationPhase::off);
  (void)m_.step(at(kT0 + kPeriod, 0.0), balancer::Request::start);
  ASSERT_EQ(m_.mode(), balancer::Mode::balance);
  EXPECT_EQ(m_.excitation().phase(), ExcitationPhase::settle) << "began at the balance after the refused start";

  balancer::ModeMachine other{cfg_};
  other.request_identification();
  (void)other.step(at(kT0, 0.0), balancer::Request::stop);
  EXPECT_FALSE(other.excitation().armed()) << "a stop cancels an experiment that has not begun";
  (void)other.step(at(kT0 + kPeriod, 0.0), balancer::Request::start);
  ASSERT_EQ(other.mode(), balancer::Mode::balance);
  EXPECT_EQ(other.excitation().phase(), ExcitationPhase::off);
}

// ---- [identify] in the loader.

std::string expect_config_error(const std::string& text) {
  try {
    (void)balancer::parse_balancer_config(text, "bal.toml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return {};
}

TEST(IdentifyConfig, ShippedFileAndDefaults) {
  const auto c = balancer::load_balancer_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/balancer.toml");
  const balancer::Identify d{};
  EXPECT_EQ(c.identify.step_nm, d.step_nm);
  EXPECT_EQ(c.identify.step_interval_s, d.step_interval_s);
  EXPECT_EQ(c.identify.steps_s, d.steps_s);
  EXPECT_EQ(c.identify.settle_s, d.settle_s);
  EXPECT_EQ(c.identify.fall_deg, d.fall_deg);
  EXPECT_EQ(c.identify.fall_max_s, d.fall_max_s);
  EXPECT_EQ(c.identify.fall_start_phi_deg, d.fall_start_phi_deg);
  EXPECT_EQ(c.identify.fall_start_phi_dot_rad_s, d.fall_start_phi_dot_rad_s);
  EXPECT_EQ(c.identify.duration_s, d.duration_s);
  const auto custom = balancer::parse_balancer_config("[identify]\nstep_nm = 0.05\nduration_s = 0\n", "bal.toml");
  EXPECT_EQ(custom.identify.step_nm, 0.05);
  EXPECT_EQ(custom.identify.duration_s, 0.0);
}

TEST(IdentifyConfig, FallDegMustBeBelowTheTiltLimitNamingBothKeys) {
  const std::string e = expect_config_error("[limits]\nmax_balance_phi_deg = 10.0\n\n[identify]\nfall_deg = 12.0\n");
  EXPECT_NE(e.find("bal.toml:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("identify.fall_deg = 12"), std::string::npos) << e;
  EXPECT_NE(e.find("limits.max_balance_phi_deg = 10"), std::string::npos) << e;
  EXPECT_NE(e.find("expected less than"), std::string::npos) << e;
  // The default fall_deg (4) against a tighter limit is refused as well.
  const std::string d = expect_config_error("[limits]\nmax_balance_phi_deg = 3.0\n[jump_up]\ncatch_deg = 2.0\n");
  EXPECT_NE(d.find("identify.fall_deg = 4"), std::string::npos) << d;
}

TEST(IdentifyConfig, OtherRulesNameFileLineKeyAndExpectation) {
  std::string e = expect_config_error("[identify]\nstep_nm = 0.5\n");
  EXPECT_NE(e.find("bal.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("identify.step_nm = 0.5"), std::string::npos) << e;
  EXPECT_NE(e.find("limits.max_torque_nm = 0.4"), std::string::npos) << e;
  e = expect_config_error("[identify]\nfall_deg = 3.0\nfall_start_phi_deg = 3.0\n");
  EXPECT_NE(e.find("bal.toml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("identify.fall_start_phi_deg"), std::string::npos) << e;
  EXPECT_NE(e.find("identify.fall_deg = 3"), std::string::npos) << e;
  e = expect_config_error("[identify]\nstep_interval_s = 0.5\nsteps_s = 0.25\n");
  EXPECT_NE(e.find("identify.steps_s = 0.25"), std::string::npos) << e;
  EXPECT_NE(e.find("identify.step_interval_s = 0.5"), std::string::npos) << e;
  e = expect_config_error("[identify]\nfall_max_s = 0\n");
  EXPECT_NE(e.find("identify.fall_max_s = 0"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, 10]"), std::string::npos) << e;
  e = expect_config_error("[identify]\nduration_s = -1\n");
  EXPECT_NE(e.find("identify.duration_s"), std::string::npos) << e;
  e = expect_config_error("[identify]\nstep_mn = 0.04\n");  // a typo is not ignored
  EXPECT_NE(e.find("identify.step_mn"), std::string::npos) << e;
}

}  // namespace
}  // namespace cubed::test
