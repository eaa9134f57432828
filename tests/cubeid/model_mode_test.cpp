// The model-based estimator mode (service/estimator/model_mode.hpp) against the fused and baseline
// modes on the identification experiment (tests/cubeid/id_experiment.hpp: free falls and torque
// steps, simulated sensors with noise and free-running clocks), with the motor driver's wheel
// speed and torque as its inputs; its process model against the plant's own equation; and what
// it does without those inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "config/config.hpp"
#include "estimator/estimator.hpp"
#include "id_experiment.hpp"
#include "pipeline/estimator_input.hpp"
#include "offline/replay_sample.hpp"
#include "sim/plant.hpp"
#include "sim/sim_config.hpp"

namespace {

using namespace cubed;

struct Errors {
  double phi_deg = 0, phi_dot = 0, phi_ddot = 0;  // RMS against the truth over valid samples
  std::size_t valid = 0, stale = 0;
};

class ModelMode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cfg_ = config::load_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/sim.toml");
    sim_ = sim::read_sim_config(cfg_);
    // Chips with noise and clocks but no offsets or gain errors: the comparison is of the
    // modes, not of a calibration (cubecal's tests cover that).
    sensors_ = sim_.sensors;
    for (std::size_t c = 0; c < 2; ++c) {
      auto& chip = sensors_.chips[c];
      chip.accel_offset_mg = chip.accel_gain_error = chip.gyro_zero_rate_dps = chip.gyro_gain_error = {0, 0, 0};
      for (std::size_t a = 0; a < 3; ++a) {
        calibration_.sensor[c].accel.axis[a].sign = calibration_.sensor[c].gyro.axis[a].sign = chip.axis_sign[a];
      }
    }
    sensors_.accel_bias_sigma_mg = sensors_.gyro_bias_sigma_dps = 0;
    rows_ = cubeid::testing::run_experiment(sim_.plant, sensors_, 5'000'000, 60.0, 5);
  }

  static Errors run(estimator::Mode mode, bool with_drive, double inertia_scale = 1.0) {
    estimator::Params p = cfg_.estimator;
    p.mode = mode;
    p.model.inertia_kg_m2 *= inertia_scale;
    estimator::Estimator est(p, calibration_);
    Errors e;
    for (const auto& r : rows_) {
      pipeline::RawRegisters raw{};
      pipeline::RawFreshness fresh;
      replay::registers_from_row(r.raw, raw, fresh);
      const estimator::DriveInput drive{with_drive, r.truth.wheel_speed, r.torque_nm};
      const estimator::Output o =
          est.update(pipeline::estimator_input(pipeline::burst_from_raw(raw, fresh), r.raw.t_ns), drive);
      if ((o.status & estimator::status::stale) != 0) ++e.stale;
      if ((o.status & estimator::status::valid) == 0) continue;
      ++e.valid;
      e.phi_deg += std::pow((o.phi - r.truth.phi) * 180 / std::numbers::pi, 2);
      e.phi_dot += std::pow(o.phi_dot - r.truth.phi_dot, 2);
      e.phi_ddot += std::pow(o.phi_ddot - r.truth.phi_ddot, 2);
    }
    if (e.valid > 0) {
      e.phi_deg = std::sqrt(e.phi_deg / static_cast<double>(e.valid));
      e.phi_dot = std::sqrt(e.phi_dot / static_cast<double>(e.valid));
      e.phi_ddot = std::sqrt(e.phi_ddot / static_cast<double>(e.valid));
    }
    return e;
  }

  static inline config::Config cfg_;

  static inline sim::SimConfig sim_;
  static inline sim::SensorModelParams sensors_;
  static inline estimator::Calibration calibration_;
  static inline std::vector<cubeid::testing::ExperimentRow> rows_;
};

// The process model must be the plant's equation, signs included: for random states and inputs
// (d = 0) the filter's φ̈ equals sim::Plant::phi_ddot.
TEST_F(ModelMode, ItsProcessModelIsThePlantsEquation) {
  estimator::Params p = cfg_.estimator;
  estimator::ModelFilter filter(p);
  const sim::Plant plant(sim_.plant);
  for (int i = 0; i < 50; ++i) {
    const double phi = 0.6 * std::sin(1.3 * i), phi_dot = 2.0 * std::cos(0.7 * i), wheel = 150.0 * std::sin(0.4 * i),
                 torque = 0.3 * std::cos(2.1 * i);
    estimator::model::State x;
    x << phi, phi_dot, 0.0, 0.0;
    sim::PlantInputs in;
    in.motor_torque_nm = torque;
    const double want = plant.phi_ddot({phi, phi_dot, wheel}, in);
    EXPECT_NEAR(filter.phi_ddot(x, {true, wheel, torque}), want, 1e-9 * (1 + std::fabs(want))) << i;
  }
}

// RMS errors against the truth on 60 s of falls and torque steps. The model knows each torque
// step the moment it is applied, so its φ̈ follows the step at once; the fused filter now does
// too (it widens its prior when the tangential acceleration jumps, fused.cpp), so the two are
// close on φ̈ (0.149 and 0.151 rad/s² when this was written), and the model's prediction buys
// φ and φ̇ (0.013° against 0.025°).
TEST_F(ModelMode, FollowsTorqueSteps) {
  const Errors fused = run(estimator::Mode::fused, true);
  const Errors baseline = run(estimator::Mode::baseline, true);
  const Errors model = run(estimator::Mode::model, true);
  std::printf("mode   valid   phi deg  phi_dot rad/s  phi_ddot rad/s^2   (RMS vs truth, 60 s falls + torque steps)\n");
  for (const auto& [name, e] : {std::pair{"fused", fused}, std::pair{"base ", baseline}, std::pair{"model", model}}) {
    std::printf("%s  %6zu   %7.4f  %13.4f  %16.4f\n", name, e.valid, e.phi_deg, e.phi_dot, e.phi_ddot);
  }
  ASSERT_GT(model.valid, rows_.size() * 9 / 10);
  EXPECT_LT(model.phi_ddot, 0.3) << "rad/s^2";
  EXPECT_LT(model.phi_ddot, 1.3 * fused.phi_ddot);
  EXPECT_LT(model.phi_ddot, 0.25 * baseline.phi_ddot);
  EXPECT_LT(model.phi_deg, fused.phi_deg);
  EXPECT_LT(model.phi_dot, fused.phi_dot);
}

// cubeid's parameters are estimates: with J 20 % off the disturbance state takes up the
// difference, and φ̈ and φ stay about as good.
TEST_F(ModelMode, ToleratesAWrongInertia) {
  const Errors fused = run(estimator::Mode::fused, true);
  const Errors model = run(estimator::Mode::model, true, 1.2);
  EXPECT_LT(model.phi_ddot, 0.3) << "rad/s^2";
  EXPECT_LT(model.phi_ddot, 1.3 * fused.phi_ddot);
  EXPECT_LT(model.phi_deg, 1.3 * fused.phi_deg);
}

// Without the wheel speed and torque (the service on the cube today) the mode cannot predict:
// it reports every sample stale and none valid rather than publish a blind guess.
TEST_F(ModelMode, WithoutTheDriveInputsNothingIsValid) {
  const Errors blind = run(estimator::Mode::model, false);
  EXPECT_EQ(blind.valid, 0u);
  EXPECT_EQ(blind.stale, rows_.size());
}

TEST_F(ModelMode, TheConfigSelectsItAndReadsTheIdentifiedParameters) {
  const config::Config c = config::parse_config(
      "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n[estimator]\nmode = \"model\"\n"
      "[estimator.model]\ninertia_kg_m2 = 0.015\nmass_distance_kg_m = 0.16\npivot_friction_nm_s = 0.002\n"
      "wheel_friction_nm_s = 4e-5\ndisturbance_psd_rad2_s5 = 50\n",
      "model.toml");
  EXPECT_EQ(c.estimator.mode, estimator::Mode::model);
  EXPECT_EQ(c.estimator.model.inertia_kg_m2, 0.015);
  EXPECT_EQ(c.estimator.model.mass_distance_kg_m, 0.16);
  EXPECT_EQ(c.estimator.model.pivot_friction_nm_s, 0.002);
  EXPECT_EQ(c.estimator.model.wheel_friction_nm_s, 4e-5);
  EXPECT_EQ(c.estimator.model.disturbance_psd_rad2_s5, 50.0);
  try {
    (void)config::parse_config("[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n[estimator.model]\n"
                               "inertia_kg_m2 = 0\n",
                               "bad.toml");
    FAIL() << "J = 0 must be refused";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("estimator.model.inertia_kg_m2"), std::string::npos) << e.what();
  }
}

}  // namespace
