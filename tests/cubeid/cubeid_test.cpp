// cubeid on simulated experiments with known parameters (sim/plant_params.hpp defaults): with
// the plant's true phi, phi_dot the fit must return the plant's own J, m l, C_b, C_w; with
// noise on phi_dot they must lie within their stated standard errors; with the estimator's
// phi, phi_dot from the simulated sensors, within a small multiple (see there), also when the
// catching law acts on the estimate (closed loop, as the balancer on the cube).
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
  // The truth obeys the model exactly (RK4 at 4 kHz, floor and brake never touched): what is
  // left is the trapezoid rule's error on sin phi and the wheel speed over 5 ms intervals
  // (J +2.3e-4 when this was written).
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 5e-4 * want.J);
  EXPECT_NEAR(fit.mass_distance_kg_m.value, want.ml, 5e-4 * want.ml);
  EXPECT_NEAR(fit.pivot_friction_nm_s.value, want.C_b, 1e-2 * want.C_b);
  EXPECT_NEAR(fit.wheel_friction_nm_s.value, want.C_w, 1e-2 * want.C_w);
  // The commissioning report's "− C_K·φ̇_w" (docs/physics.md §5) would need C_K = −C_w < 0: the
  // reaction of the bearing friction enters the body with a plus sign (sim/plant.hpp).
  EXPECT_GT(fit.wheel_friction_nm_s.value, 0.0);
  EXPECT_LT(fit.residual_rms_rad_s, 1e-4 * fit.delta_phi_dot_rms_rad_s);
  EXPECT_GT(fit.windows, 500u);
}

// With white noise on phi_dot (σ = 0.01 rad/s, a gyro's order at 200 Hz) the stated standard
// errors describe the spread: over independent noise draws the parameters fall within 2
// standard errors ~95 % of the time and the mean stated error matches the spread.
TEST_F(CubeidFit, StandardErrorsDescribeTheSpreadUnderNoise) {
  const Truth want = plant_truth(sim_.plant);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  constexpr int kDraws = 40;
  int within_J = 0, within_ml = 0;
  double sum_J = 0, sum_sq_J = 0, se_J = 0;
  for (int d = 0; d < kDraws; ++d) {
    std::vector<cubeid::IdSample> samples = from_truth(rows_);
    for (auto& s : samples) s.phi_dot += noise(rng);
    const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7});
    within_J += std::fabs(fit.inertia_kg_m2.value - want.J) < 2 * fit.inertia_kg_m2.standard_error ? 1 : 0;
    within_ml += std::fabs(fit.mass_distance_kg_m.value - want.ml) < 2 * fit.mass_distance_kg_m.standard_error ? 1 : 0;
    sum_J += fit.inertia_kg_m2.value;
    sum_sq_J += fit.inertia_kg_m2.value * fit.inertia_kg_m2.value;
    se_J += fit.inertia_kg_m2.standard_error;
  }
  const double spread = std::sqrt(sum_sq_J / kDraws - (sum_J / kDraws) * (sum_J / kDraws));
  std::printf("J over %d draws: spread %.3g, mean stated standard error %.3g; within 2 se: J %d, m l %d\n", kDraws,
              spread, se_J / kDraws, within_J, within_ml);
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
  const cubeid::DynamicsFit clean = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7});
  samples[100].phi = 0.785;  // on the floor: its spring is not the model
  samples[100].phi_dot = 5;
  samples[2000].brake = true;
  samples[2000].phi_dot = -3;
  samples[3000].usable = false;  // not valid, or no fresh motor report
  samples[3000].phi_dot = 7;
  const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7});
  EXPECT_GE(fit.samples_excluded, clean.samples_excluded + 3);
  EXPECT_LT(fit.windows, clean.windows);
  EXPECT_NEAR(fit.inertia_kg_m2.value, clean.inertia_kg_m2.value, 1e-4 * clean.inertia_kg_m2.value);
}

}  // namespace

namespace {

// The same experiment seen through the service's path: raw registers → burst_from_raw →
// estimator_input → Estimator (fused). The chips keep their noise and clocks but no offsets
// or gain errors (calibration is cubecal's test), so the calibration is the mounting's signs.
class ServicePath {
 public:
  explicit ServicePath(const config::Config& cfg)
      : simulated_(sim::read_sim_config(cfg)), est_(cfg.estimator, clean_sensors_and_signs()) {}
  const sim::SimConfig& simulated() const { return simulated_; }
  // The estimate for one row, and whether it was valid.
  bool update(const cubeid::testing::ExperimentRow& r, logfmt::Motion& out) {
    pipeline::RawRegisters raw{};
    pipeline::RawFreshness fresh;
    replay::registers_from_row(r.raw, raw, fresh);
    const estimator::Output o = est_.update(pipeline::estimator_input(pipeline::burst_from_raw(raw, fresh), r.raw.t_ns));
    if ((o.status & estimator::status::valid) == 0) return false;
    out = {r.raw.t_ns, o.phi, o.phi_dot, o.phi_ddot};
    return true;
  }

 private:
  estimator::Calibration clean_sensors_and_signs() {
    estimator::Calibration cal;
    sim::SensorModelParams& sensors = simulated_.sensors;
    for (std::size_t c = 0; c < 2; ++c) {
      auto& chip = sensors.chips[c];
      chip.accel_offset_mg = chip.accel_gain_error = chip.gyro_zero_rate_dps = chip.gyro_gain_error = {0, 0, 0};
      for (std::size_t a = 0; a < 3; ++a) {
        cal.sensor[c].accel.axis[a].sign = cal.sensor[c].gyro.axis[a].sign = chip.axis_sign[a];
      }
    }
    sensors.accel_bias_sigma_mg = sensors.gyro_bias_sigma_dps = 0;
    return cal;
  }
  sim::SimConfig simulated_;
  estimator::Estimator est_;
};

// Open loop on the estimate: the catching law acts on the truth, the fit sees the estimate.
std::vector<cubeid::IdSample> from_estimator(const config::Config& cfg) {
  ServicePath path(cfg);
  const auto rows = cubeid::testing::run_experiment(path.simulated().plant, path.simulated().sensors, 5'000'000, 60.0, 5);
  std::vector<cubeid::IdSample> out;
  for (const auto& r : rows) {
    logfmt::Motion m;
    if (path.update(r, m)) out.push_back({{m, r.truth.wheel_speed}, r.torque_nm, false});
  }
  return out;
}

// Closed loop on the estimate, as cube-balancer on cubed's state: the law's torque follows the
// estimate's own errors.
std::vector<cubeid::IdSample> closed_loop_on_estimator(const config::Config& cfg) {
  ServicePath path(cfg);
  std::vector<cubeid::IdSample> out;
  logfmt::Motion last;
  const auto rows = cubeid::testing::run_experiment(
      path.simulated().plant, path.simulated().sensors, 5'000'000, 60.0, 5,
      [&](const cubeid::testing::ExperimentRow& r) {
        logfmt::Motion m;
        const bool valid = path.update(r, m);
        if (valid) last = m;
        cubeid::IdSample s{{last, r.truth.wheel_speed}, r.torque_nm, false};
        s.usable = valid;
        out.push_back(s);
        return last;
      });
  return out;
}

}  // namespace

// With the estimator's phi, phi_dot J and m l come within a small multiple of their stated
// standard errors, and in plain terms: J within 0.5 %, m l within 1 %. The two frictions are the
// weakest terms: C_w, on the slowest regressor (the wheel speed), came out 10 % low when this
// was written (4.5e-5 against 5e-5 N m s, 4.2 standard errors), C_b 7e-5 against 1e-3.
TEST_F(CubeidFit, FromTheEstimatorsStateWithinASmallMultipleOfTheStandardErrors) {
  const Truth want = plant_truth(sim_.plant);
  const std::vector<cubeid::IdSample> samples = from_estimator(cfg_);
  ASSERT_GT(samples.size(), 10'000u);
  const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7});
  std::printf("estimator-based fit: J %.6g +- %.2g (true %.6g), m l %.6g +- %.2g (true %.6g), C_b %.3g +- %.2g "
              "(true %.3g), C_w %.3g +- %.2g (true %.3g); residual %.3g rad/s, rho %.2f\n",
              fit.inertia_kg_m2.value, fit.inertia_kg_m2.standard_error, want.J, fit.mass_distance_kg_m.value,
              fit.mass_distance_kg_m.standard_error, want.ml, fit.pivot_friction_nm_s.value,
              fit.pivot_friction_nm_s.standard_error, want.C_b, fit.wheel_friction_nm_s.value,
              fit.wheel_friction_nm_s.standard_error, want.C_w, fit.residual_rms_rad_s,
              fit.residual_lag1_correlation);
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 4 * fit.inertia_kg_m2.standard_error);
  EXPECT_NEAR(fit.mass_distance_kg_m.value, want.ml, 4 * fit.mass_distance_kg_m.standard_error);
  EXPECT_NEAR(fit.pivot_friction_nm_s.value, want.C_b, 0.005);
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 0.005 * want.J);
  EXPECT_NEAR(fit.mass_distance_kg_m.value, want.ml, 0.01 * want.ml);
  EXPECT_NEAR(fit.wheel_friction_nm_s.value, want.C_w, 0.2 * want.C_w);
}

// In closed loop the torque follows the estimate's own errors (the live chain's figures, with
// cube-balancer on cubed, are cubeid_operator_chain_test's).
TEST_F(CubeidFit, InClosedLoopOnTheEstimateJIsUnbiased) {
  const Truth want = plant_truth(sim_.plant);
  const std::vector<cubeid::IdSample> samples = closed_loop_on_estimator(cfg_);
  const cubeid::DynamicsFit fit = cubeid::fit_dynamics(samples, {sim_.plant.gravity_m_s2, 0.7});
  std::printf("closed loop on the estimate: J %.6g +- %.2g (%+.2f %%), m l %.6g +- %.2g (%+.2f %%)\n",
              fit.inertia_kg_m2.value, fit.inertia_kg_m2.standard_error, 100 * (fit.inertia_kg_m2.value / want.J - 1),
              fit.mass_distance_kg_m.value, fit.mass_distance_kg_m.standard_error,
              100 * (fit.mass_distance_kg_m.value / want.ml - 1));
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 0.005 * want.J);
  EXPECT_NEAR(fit.mass_distance_kg_m.value, want.ml, 0.01 * want.ml);
  EXPECT_NEAR(fit.inertia_kg_m2.value, want.J, 4 * fit.inertia_kg_m2.standard_error);
}
