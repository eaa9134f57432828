// cubeid on simulated experiments with known parameters (sim/plant_params.hpp defaults): with
// the plant's true phi, phi_ddot the fit must return the plant's own J, m l, C_b, C_w; with
// noise on phi_ddot they must lie within their stated standard errors; with the estimator's
// phi, phi_dot, phi_ddot from the simulated sensors, within a small multiple (see there).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "config/config.hpp"
#include "dynamics_fit.hpp"
#include "estimator/estimator.hpp"
#include "id_experiment.hpp"
#include "logfmt/state_log.hpp"
#include "model_toml.hpp"
#include "pipeline/estimator_input.hpp"
#include "offline/replay_sample.hpp"
#include "sim/sim_config.hpp"

namespace {

using namespace cubed;

struct Truth {
  double J, ml, C_b, C_w;
};

Truth plant_truth(const sim::PlantParams& p) {
  return {p.body_inertia_kg_m2 + p.wheel_mass_kg * p.wheel_distance_m * p.wheel_distance_m,
          p.body_mass_kg * p.body_com_distance_m + p.wheel_mass_kg * p.wheel_distance_m, p.pivot_friction_nm_s,
          p.wheel_friction_nm_s};
}

std::vector<cubeid::IdSample> from_truth(const std::vector<cubeid::testing::ExperimentRow>& rows) {
  std::vector<cubeid::IdSample> out;
  for (const auto& r : rows) {
    out.push_back({r.truth, r.torque_nm, false});
  }
  return out;
}

class CubeidFit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cfg_ = config::load_config(std::string(std::getenv("CUBED_SOURCE_DIR")) + "/config/sim.toml");
    sim_ = sim::read_sim_config(cfg_);
    rows_ = cubeid::testing::run_experiment(sim_.plant, sim_.sensors, 5'000'000, 60.0, 5);
  }
  static inline config::Config cfg_;
  static inline sim::SimConfig sim_;
  static inline std::vector<cubeid::testing::ExperimentRow> rows_;
};

// The written table always loads with the service's own loader: a friction fitted below 0 (a
// small term drowned in noise) is written as 0 and said so; an inertia the loader would refuse
// is refused here, before anything is written.
TEST(ModelTable, NegativeFrictionIsWrittenAsZeroAndAnUnloadableInertiaIsRefused) {
  cubeid::DynamicsFit fit;
  fit.inertia_kg_m2 = {0.0150, 1.7e-4};
  fit.mass_distance_kg_m = {0.156, 2.6e-3};
  fit.pivot_friction_nm_s = {-8.9e-3, 2.7e-3};
  fit.wheel_friction_nm_s = {4.7e-5, 5.7e-6};
  std::ostringstream table;
  cubeid::write_model_toml(table, fit, "test");
  EXPECT_NE(table.str().find("fitted -0.0089 +- 0.0027, below 0"), std::string::npos) << table.str();
  const config::Config cfg = config::parse_config(
      "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n[estimator]\nmode = \"model\"\n" + table.str(),
      "model.toml");
  EXPECT_EQ(cfg.estimator.model.pivot_friction_nm_s, 0.0);
  EXPECT_EQ(cfg.estimator.model.wheel_friction_nm_s, 4.7e-5);
  EXPECT_EQ(cfg.estimator.model.inertia_kg_m2, 0.0150);
  ASSERT_EQ(cubeid::model_table_notes(fit).size(), 1u);

  fit.inertia_kg_m2 = {-0.01, 0.02};
  std::ostringstream refused;
  try {
    cubeid::write_model_toml(refused, fit, "test");
    ADD_FAILURE() << "a negative inertia was written";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inertia_kg_m2 = -0.01 +- 0.02 is outside (0, 1]"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(refused.str(), "") << "nothing written";
}

TEST_F(CubeidFit, TheExperimentExercisesEveryRegressor) {
  double max_phi = 0, max_wheel = 0, max_torque = 0;
  std::size_t motor_off = 0;
  for (const auto& r : rows_) {
    max_phi = std::max(max_phi, std::fabs(r.truth.phi));
    max_wheel = std::max(max_wheel, std::fabs(r.truth.wheel_speed));
    max_torque = std::max(max_torque, std::fabs(r.torque_nm));
    motor_off += r.torque_nm == 0.0 ? 1 : 0;
  }
  EXPECT_GT(max_phi, 0.07);     // falls past 4°
  EXPECT_LT(max_phi, 0.5);      // and are caught well before the floor
  EXPECT_GT(max_wheel, 10.0);   // the steps wind the wheel up
  EXPECT_GT(max_torque, 0.04);
  EXPECT_GT(motor_off, 200u);   // free-fall rows
}

TEST_F(CubeidFit, RecoversThePlantsParametersFromItsTrueState) {
  const Truth want = plant_truth(sim_.plant);
  const cubeid::DynamicsFit fit = cubeid::fit_dynamics(from_truth(rows_), {sim_.plant.gravity_m_s2, 0.7});
  // The truth obeys the model exactly (RK4 at 4 kHz, floor and brake never touched): only
  // rounding is left.
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 1e-6 * want.J);
  EXPECT_NEAR(fit.mass_distance_kg_m.value, want.ml, 1e-6 * want.ml);
  EXPECT_NEAR(fit.pivot_friction_nm_s.value, want.C_b, 1e-4 * want.C_b);
  EXPECT_NEAR(fit.wheel_friction_nm_s.value, want.C_w, 1e-3 * want.C_w);
  // The commissioning report's "− C_K·φ̇_w" (docs/physics.md §5) would need C_K = −C_w < 0: the
  // reaction of the bearing friction enters the body with a plus sign (sim/plant.hpp).
  EXPECT_GT(fit.wheel_friction_nm_s.value, 0.0);
  EXPECT_LT(fit.residual_rms_rad_s2, 1e-6 * fit.phi_ddot_rms_rad_s2);
}

// With white noise on phi_ddot (σ = 0.5 rad/s², a tangential-difference estimate's order) the
// least-squares errors are what the residual covariance says: over independent noise draws
// the parameters fall within 2 standard errors ~95 % of the time and the stated error matches
// the spread.
TEST_F(CubeidFit, StandardErrorsDescribeTheSpreadUnderNoise) {
  const Truth want = plant_truth(sim_.plant);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  constexpr int kDraws = 40;
  int within_J = 0, within_ml = 0;
  double sum_J = 0, sum_sq_J = 0, se_J = 0;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<cubeid::IdSample> samples = from_truth(rows_);
    for (auto& s : samples) s.phi_ddot += noise(rng);
    const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7});
    within_J += std::fabs(fit.inertia_kg_m2.value - want.J) < 2 * fit.inertia_kg_m2.standard_error ? 1 : 0;
    within_ml += std::fabs(fit.mass_distance_kg_m.value - want.ml) < 2 * fit.mass_distance_kg_m.standard_error ? 1 : 0;
    sum_J += fit.inertia_kg_m2.value;
    sum_sq_J += fit.inertia_kg_m2.value * fit.inertia_kg_m2.value;
    se_J += fit.inertia_kg_m2.standard_error;
  }
  const double spread = std::sqrt(sum_sq_J / kDraws - (sum_J / kDraws) * (sum_J / kDraws));
  EXPECT_GE(within_J, 33);  // 95 % of 40 is 38; 33 leaves room for chance
  EXPECT_GE(within_ml, 33);
  EXPECT_NEAR(se_J / kDraws, spread, 0.35 * spread);
}

TEST_F(CubeidFit, RefusesAFreeFallAloneAndSaysWhichExperimentIsMissing) {
  std::vector<cubeid::IdSample> fall;
  for (const auto& s : from_truth(rows_)) {
    if (s.torque_nm == 0.0) fall.push_back(s);
  }
  try {
    (void)cubeid::fit_dynamics(fall, {sim_.plant.gravity_m_s2, 0.7});
    FAIL() << "a fit without torque must be refused";
  } catch (const std::invalid_argument& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("motor_torque_nm (torque steps)"), std::string::npos) << why;
  }
}

TEST_F(CubeidFit, LeavesOutRowsOnTheFloorAndBraked) {
  std::vector<cubeid::IdSample> samples = from_truth(rows_);
  cubeid::IdSample floor = samples[100];
  floor.phi = 0.785;
  floor.phi_ddot = 500;  // the floor spring: not the model
  samples.push_back(floor);
  cubeid::IdSample braked = samples[200];
  braked.brake = true;
  braked.phi_ddot = -300;
  samples.push_back(braked);
  const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7});
  EXPECT_EQ(fit.rows_excluded, 2u);
  EXPECT_NEAR(fit.inertia_kg_m2.value, plant_truth(sim_.plant).J, 1e-6);
}

}  // namespace

namespace {

// The same experiment seen through the service's path: raw registers → burst_from_raw →
// estimator_input → Estimator (fused). The chips keep their noise and clocks but no offsets
// or gain errors (calibration is cubecal's test), so the calibration is the mounting's signs.
std::vector<cubeid::IdSample> from_estimator(const config::Config& cfg) {
  const sim::SimConfig simulated = sim::read_sim_config(cfg);
  sim::SensorModelParams sensors = simulated.sensors;
  estimator::Calibration cal;
  for (std::size_t c = 0; c < 2; ++c) {
    auto& chip = sensors.chips[c];
    chip.accel_offset_mg = chip.accel_gain_error = chip.gyro_zero_rate_dps = chip.gyro_gain_error = {0, 0, 0};
    for (std::size_t a = 0; a < 3; ++a) {
      cal.sensor[c].accel.axis[a].sign = cal.sensor[c].gyro.axis[a].sign = chip.axis_sign[a];
    }
  }
  sensors.accel_bias_sigma_mg = sensors.gyro_bias_sigma_dps = 0;
  const auto rows = cubeid::testing::run_experiment(simulated.plant, sensors, 5'000'000, 60.0, 5);
  estimator::Estimator est(cfg.estimator, cal);
  std::vector<cubeid::IdSample> out;
  for (const auto& r : rows) {
    pipeline::RawRegisters raw{};
    pipeline::RawFreshness fresh;
    replay::registers_from_row(r.raw, raw, fresh);
    const estimator::Output o = est.update(pipeline::estimator_input(pipeline::burst_from_raw(raw, fresh), r.raw.t_ns));
    if ((o.status & estimator::status::valid) == 0) continue;
    out.push_back({{{r.raw.t_ns, o.phi, o.phi_dot, o.phi_ddot}, r.truth.wheel_speed}, r.torque_nm, false});
  }
  return out;
}

}  // namespace

// The estimator's phi_ddot is noisy (residual ~0.1 rad/s² against ~2.5 rad/s² of signal) and
// smooth: its error is correlated over several samples, and for a few samples after a torque
// step it still settles (it follows the step within a sample, fused.cpp, but its jerk does not). With the rows after a step left out (settle 100 ms) the fit comes
// within 4 of its stated (AR(1)-inflated) standard errors: the lag-1 inflation (~1.9 here)
// does not capture the whole correlation length of the filter's error, and the weakest term,
// the pivot friction (0.07·phi_dot ≈ 0.03 rad/s²), also takes up the estimator's small
// phi_dot errors. Without the settling J comes out further off (0.56 % against 0.37 % when
// this was written; ~1 % before the fused filter followed torque steps).
TEST_F(CubeidFit, FromTheEstimatorsPhiAndPhiDdotWithinASmallMultipleOfTheStandardErrors) {
  const Truth want = plant_truth(sim_.plant);
  const std::vector<cubeid::IdSample> samples = from_estimator(cfg_);
  ASSERT_GT(samples.size(), 10'000u);
  const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7, 100'000'000, 0.02});
  std::printf("estimator-based fit: J %.6g +- %.2g (true %.6g), m l %.6g +- %.2g (true %.6g), C_b %.3g +- %.2g "
              "(true %.3g), C_w %.3g +- %.2g (true %.3g); residual %.3g rad/s^2, rho %.2f\n",
              fit.inertia_kg_m2.value, fit.inertia_kg_m2.standard_error, want.J, fit.mass_distance_kg_m.value,
              fit.mass_distance_kg_m.standard_error, want.ml, fit.pivot_friction_nm_s.value,
              fit.pivot_friction_nm_s.standard_error, want.C_b, fit.wheel_friction_nm_s.value,
              fit.wheel_friction_nm_s.standard_error, want.C_w, fit.residual_rms_rad_s2,
              fit.residual_lag1_correlation);
  EXPECT_GT(fit.standard_error_inflation, 1.2);  // the correlation is there and accounted for
  // Since the simulated dies run at cubed's own rates (sensor 2's accelerometer at 400 Hz, the
  // gyros at 380 Hz, each on its own clock), the estimator's phi_ddot keeps an error that
  // follows phi_dot (what the dies' unknown sample phases leave after the timing model): the
  // pivot friction, the weakest term, takes it up (0.0037 against 0.001 N m s) and m l moves
  // by 0.5 %. J and C_w stay within their standard errors.
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 4 * fit.inertia_kg_m2.standard_error);
  EXPECT_NEAR(fit.wheel_friction_nm_s.value, want.C_w, 4 * fit.wheel_friction_nm_s.standard_error);
  EXPECT_NEAR(fit.pivot_friction_nm_s.value, want.C_b, 0.005);
  // And in plain terms: J within 0.5 %, m l within 1 %, C_w within 5 %.
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 0.005 * want.J);
  EXPECT_NEAR(fit.mass_distance_kg_m.value, want.ml, 0.01 * want.ml);
  EXPECT_NEAR(fit.wheel_friction_nm_s.value, want.C_w, 0.05 * want.C_w);

  const cubeid::DynamicsFit unsettled = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7, 0, 0.02});
  EXPECT_GT(std::fabs(unsettled.inertia_kg_m2.value - want.J), std::fabs(fit.inertia_kg_m2.value - want.J));
}
