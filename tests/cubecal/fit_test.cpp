// The pieces of cubecal fit on synthetic data where the answer is known exactly: the least-
// squares line and its standard errors, the pose fit's recovery and its refusals, the z axes
// from the two faces and their refusals, the TOML round trip through the service's loader, the
// --pose and --face arguments and the stillness check.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "calibration_toml.hpp"
#include "config/config.hpp"
#include "fit_command.hpp"
#include "offline/least_squares.hpp"
#include "lsm9ds0/decode.hpp"
#include "offline/pose_fit.hpp"
#include "stillness.hpp"

namespace {

using namespace cubed;

constexpr double kDegToRad = std::numbers::pi / 180.0;

TEST(LeastSquares, StandardErrorsMatchTheSpreadOverRepeatedExperiments) {
  // y = 2x + 1 + N(0, 0.1²): the reported standard error of the slope must match the spread of
  // the slope over independent repetitions, and the residual sigma the noise.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  constexpr int kRepeats = 300, kN = 50;
  double sum = 0, sum_sq = 0, se_sum = 0, sigma_sum = 0;
  for (int r = 0; r < kRepeats; ++r) {
    Eigen::MatrixXd X(kN, 2);
    Eigen::VectorXd y(kN);
    for (int i = 0; i < kN; ++i) {
      const double x = -1.0 + 2.0 * i / (kN - 1);
      X(i, 0) = x;
      X(i, 1) = 1.0;
      y[i] = 2.0 * x + 1.0 + noise(rng);
    }
    const auto fit = offline::fit_least_squares(X, y, "test", {"x", "1"});
    sum += fit.coefficients[0];
    sum_sq += fit.coefficients[0] * fit.coefficients[0];
    se_sum += fit.standard_errors[0];
    sigma_sum += fit.residual_sigma;
  }
  const double mean = sum / kRepeats;
  const double spread = std::sqrt(sum_sq / kRepeats - mean * mean);
  EXPECT_NEAR(mean, 2.0, 3 * spread / std::sqrt(kRepeats));
  EXPECT_NEAR(se_sum / kRepeats, spread, 0.15 * spread);
  EXPECT_NEAR(sigma_sum / kRepeats, 0.1, 0.01);
}

TEST(LeastSquares, RefusesColumnsTheDataCannotSeparate) {
  Eigen::MatrixXd X(5, 2);
  X << 1, 2, 2, 4, 3, 6, 4, 8, 5, 10;
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(5, 0, 1);
  try {
    (void)offline::fit_least_squares(X, y, "dyn", {"sin phi", "torque"});
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot separate the coefficients (sin phi, torque)"), std::string::npos)
        << e.what();
  }
  X.col(1).setZero();
  EXPECT_THROW((void)offline::fit_least_squares(X, y, "dyn", {"sin phi", "torque"}), std::invalid_argument);
}

TEST(LeastSquares, SeparatesColumnsOfVeryDifferentScale) {
  // cubeid's regressors: sin φ ~ 0.1, a torque ~ 1e-3 N m. Column scaling must keep both.
  Eigen::MatrixXd X(40, 2);
  Eigen::VectorXd y(40);
  for (int i = 0; i < 40; ++i) {
    X(i, 0) = 0.1 * std::sin(0.3 * i);
    X(i, 1) = 1e-4 * std::cos(0.7 * i);
    y[i] = 100 * X(i, 0) - 70 * X(i, 1);
  }
  const auto fit = offline::fit_least_squares(X, y, "scale", {"a", "c"});
  EXPECT_NEAR(fit.coefficients[0], 100, 1e-9);
  EXPECT_NEAR(fit.coefficients[1], -70, 1e-6);
}

// A pose as ideal chips would read it: cube-frame f at rest, turned into chip axes by
// chip = sign·(f·(1 + gain) + offset) (the simulator's sensor model, sim/sensor_model.hpp).
struct Chip {
  std::array<double, 3> sign{-1, -1, 1}, gain{0.04, -0.03, 0}, offset{0.3, -0.2, 0};
};

// n samples of the cube-frame specific force f through both chips.
std::vector<estimator::Input> synthetic_samples(const estimator::Vec3& f, const std::array<Chip, 2>& chips,
                                                std::size_t n) {
  std::vector<estimator::Input> samples;
  for (std::size_t i = 0; i < n; ++i) {
    estimator::Input in;
    in.edge_time_ns = 10'000'000'000 + static_cast<int64_t>(i) * 5'000'000;
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) {
        in.sensor[s].accel_mps2[a] = chips[s].sign[a] * (f[a] * (1 + chips[s].gain[a]) + chips[s].offset[a]);
        in.sensor[s].gyro_rad_s[a] = 0.01 * static_cast<double>(a + 1) * (s == 0 ? 1 : -1);
      }
      in.sensor[s].ok = in.sensor[s].accel_fresh = in.sensor[s].gyro_fresh = true;
    }
    samples.push_back(in);
  }
  return samples;
}

constexpr double kG = 9.80665;

// At rest in pose phi with the print tilt theta (team convention, two_accel_geometry.hpp).
offline::PoseRecording synthetic_pose(double phi_deg, const std::array<Chip, 2>& chips, std::size_t n = 20,
                                      double theta_deg = 0.0) {
  offline::PoseRecording p;
  p.phi_rad = phi_deg * kDegToRad;
  p.source = "pose" + std::to_string(static_cast<int>(phi_deg)) + ".csv";
  const double t = theta_deg * kDegToRad;
  const estimator::Vec3 f{-kG * std::sin(p.phi_rad) * std::cos(t), kG * std::cos(p.phi_rad) * std::cos(t),
                          kG * std::sin(t)};
  p.samples = synthetic_samples(f, chips, n);
  return p;
}

// Lying on a large face: f = (0, 0, +g) z up, (0, 0, −g) z down.
offline::FaceRecording synthetic_face(offline::Face face, const std::array<Chip, 2>& chips) {
  const double up = face == offline::Face::z_up ? 1.0 : -1.0;
  return {face, std::string("face_") + offline::face_name(face) + ".csv",
          synthetic_samples({0.0, 0.0, up * kG}, chips, 20)};
}

std::vector<offline::FaceRecording> both_faces(const std::array<Chip, 2>& chips) {
  return {synthetic_face(offline::Face::z_up, chips), synthetic_face(offline::Face::z_down, chips)};
}

std::vector<offline::PoseRecording> seven_poses(const std::array<Chip, 2>& chips) {
  std::vector<offline::PoseRecording> poses;
  for (double deg : {-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0}) poses.push_back(synthetic_pose(deg, chips));
  return poses;
}

TEST(PoseFit, RecoversSignsScalesAndOffsetsExactlyFromNoiselessPoses) {
  std::array<Chip, 2> chips;
  chips[1].sign = {1, -1, -1};
  chips[1].gain = {-0.05, 0.02, 0};
  chips[1].offset = {-0.1, 0.25, 0};
  const offline::PoseFit fit = offline::fit_poses(seven_poses(chips), {}, estimator::Params{});
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t a = 0; a < 2; ++a) {
      const estimator::AxisCalibration& c = fit.calibration.sensor[s].accel.axis[a];
      EXPECT_EQ(c.sign, chips[s].sign[a]);
      EXPECT_NEAR(c.scale, 1 / (1 + chips[s].gain[a]), 1e-9);
      EXPECT_NEAR(c.offset, -chips[s].offset[a] / (1 + chips[s].gain[a]), 1e-9);
      EXPECT_LT(fit.accel[s][a].residual_rms, 1e-9);
    }
    EXPECT_EQ(fit.calibration.sensor[s].accel.axis[2].sign, chips[s].sign[0] * chips[s].sign[1]);
    // Gyro offsets cancel the rate at rest in the cube frame.
    for (std::size_t a = 0; a < 3; ++a) {
      const estimator::AxisCalibration& g = fit.calibration.sensor[s].gyro.axis[a];
      EXPECT_NEAR(g.sign * g.scale * 0.01 * static_cast<double>(a + 1) * (s == 0 ? 1 : -1) + g.offset, 0.0, 1e-12);
    }
  }
  EXPECT_NEAR(fit.theta_used_rad, 0.0, 1e-12);
}

std::string refusal(const std::vector<offline::PoseRecording>& poses) {
  try {
    (void)offline::fit_poses(poses, {}, estimator::Params{});
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(PoseFit, RefusesFewerThanThreeDistinctAngles) {
  const std::array<Chip, 2> chips;
  const std::string why = refusal({synthetic_pose(0, chips), synthetic_pose(30, chips), synthetic_pose(30.5, chips)});
  EXPECT_NE(why.find("2 distinct pose angle(s)"), std::string::npos) << why;
}

TEST(PoseFit, RefusesASensorThatDidNotChange) {
  std::vector<offline::PoseRecording> poses = seven_poses({});
  for (offline::PoseRecording& p : poses) {
    for (estimator::Input& in : p.samples) in.sensor[1].accel_mps2[0] = 0.5;  // stuck
  }
  const std::string why = refusal(poses);
  EXPECT_NE(why.find("sensor2 accel x"), std::string::npos) << why;
  EXPECT_NE(why.find("dead or stuck"), std::string::npos) << why;
}

TEST(PoseFit, RefusesASaturatedAxisNamingThePoseFile) {
  std::vector<offline::PoseRecording> poses = seven_poses({});
  poses[2].samples[3].sensor[0].saturated = true;
  poses[2].samples[3].sensor[0].accel_mps2[1] = 32767 * lsm9ds0::kAccelMps2PerLsb;
  const std::string why = refusal(poses);
  EXPECT_NE(why.find("pose-15.csv: sensor1 accel axis y saturated"), std::string::npos) << why;
}

TEST(PoseFit, RefusesFailedTransfers) {
  std::vector<offline::PoseRecording> poses = seven_poses({});
  poses[0].samples[0].sensor[1].ok = false;
  const std::string why = refusal(poses);
  EXPECT_NE(why.find("pose-45.csv: 1 sample(s) with a failed transfer"), std::string::npos) << why;
}

// Chips with z errors (and chip 2 turned about y: x and z inverted), a print tilt of 1.5°.
std::array<Chip, 2> chips_with_z_errors() {
  std::array<Chip, 2> chips;
  chips[0].gain = {0.04, -0.03, 0.02};
  chips[0].offset = {0.3, -0.2, 0.196};  // z: 20 mg
  chips[1].sign = {-1, 1, -1};
  chips[1].gain = {-0.05, 0.02, -0.01};
  chips[1].offset = {-0.1, 0.25, -0.196};
  return chips;
}

std::vector<offline::PoseRecording> seven_tilted_poses(const std::array<Chip, 2>& chips, double theta_deg) {
  std::vector<offline::PoseRecording> poses;
  for (double deg : {-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0}) {
    poses.push_back(synthetic_pose(deg, chips, 20, theta_deg));
  }
  return poses;
}

TEST(FaceFit, RecoversTheZAxesAndTheTrueThetaExactlyFromNoiselessFaces) {
  const std::array<Chip, 2> chips = chips_with_z_errors();
  const offline::PoseFit fit =
      offline::fit_poses(seven_tilted_poses(chips, 1.5), {}, estimator::Params{}, both_faces(chips));
  ASSERT_TRUE(fit.faces.has_value());
  for (std::size_t s = 0; s < 2; ++s) {
    SCOPED_TRACE("sensor" + std::to_string(s + 1));
    const estimator::AxisCalibration& z = fit.calibration.sensor[s].accel.axis[2];
    EXPECT_EQ(z.sign, chips[s].sign[2]);
    EXPECT_NEAR(z.scale, 1 / (1 + chips[s].gain[2]), 1e-12);
    EXPECT_NEAR(z.offset, -chips[s].offset[2] / (1 + chips[s].gain[2]), 1e-12);
    // The in-plane fit is exact too: its targets' cos Θ is the calibrated Θ.
    for (std::size_t a = 0; a < 2; ++a) {
      EXPECT_NEAR(fit.calibration.sensor[s].accel.axis[a].scale, 1 / (1 + chips[s].gain[a]), 1e-9);
    }
    // The faces read (0, 0, ±g) with the whole calibration.
    for (std::size_t f = 0; f < 2; ++f) {
      EXPECT_NEAR(fit.face_f[f][s][0], 0.0, 1e-9);
      EXPECT_NEAR(fit.face_f[f][s][1], 0.0, 1e-9);
      EXPECT_NEAR(fit.face_f[f][s][2], f == 0 ? kG : -kG, 1e-9);
    }
    EXPECT_NEAR(fit.theta_rad[s], 1.5 * kDegToRad, 1e-9);
  }
  EXPECT_NEAR(fit.theta_used_rad, 1.5 * kDegToRad, 1e-12);
  ASSERT_EQ(fit.theta_pose_rad.size(), 7u);
  for (double t : fit.theta_pose_rad) EXPECT_NEAR(t, 1.5 * kDegToRad, 1e-9);
}

TEST(FaceFit, WithoutTheFacesZIsIdentityAndThetaCarriesTheOffsets) {
  const std::array<Chip, 2> chips = chips_with_z_errors();
  const offline::PoseFit fit = offline::fit_poses(seven_tilted_poses(chips, 1.5), {}, estimator::Params{});
  EXPECT_FALSE(fit.faces.has_value());
  for (std::size_t s = 0; s < 2; ++s) {
    const estimator::AxisCalibration& z = fit.calibration.sensor[s].accel.axis[2];
    EXPECT_EQ(z.sign, chips[s].sign[0] * chips[s].sign[1]);
    EXPECT_EQ(z.scale, 1.0);
    EXPECT_EQ(z.offset, 0.0);
  }
  // +20 mg on chip 1, −20 mg on chip 2 (in the cube frame): G_z gains (1 + mu)·20 mg.
  for (double t : fit.theta_pose_rad) EXPECT_GT(t - 1.5 * kDegToRad, 2.0 * kDegToRad);
}

std::string face_refusal(const std::vector<offline::FaceRecording>& faces) {
  const std::array<Chip, 2> chips = chips_with_z_errors();
  try {
    (void)offline::fit_poses(seven_tilted_poses(chips, 1.5), {}, estimator::Params{}, faces);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(FaceFit, RefusesOneFaceOnly) {
  const std::array<Chip, 2> chips = chips_with_z_errors();
  const std::string up = face_refusal({synthetic_face(offline::Face::z_up, chips)});
  EXPECT_NE(up.find("only the z-up face is given (face_z-up.csv)"), std::string::npos) << up;
  EXPECT_NE(up.find("--face z-down"), std::string::npos) << up;
  const std::string down = face_refusal({synthetic_face(offline::Face::z_down, chips)});
  EXPECT_NE(down.find("only the z-down face is given (face_z-down.csv)"), std::string::npos) << down;
  const std::string twice = face_refusal({synthetic_face(offline::Face::z_up, chips),
                                          synthetic_face(offline::Face::z_up, chips),
                                          synthetic_face(offline::Face::z_down, chips)});
  EXPECT_NE(twice.find("2 z-up recordings given"), std::string::npos) << twice;
}

TEST(FaceFit, RefusesARecordingOfACubeNotLyingOnAFace) {
  const std::array<Chip, 2> chips = chips_with_z_errors();
  // Standing on its edge (a pose about the pivot given as a face).
  offline::FaceRecording edge{offline::Face::z_down, "edge.csv", synthetic_pose(10, chips).samples};
  const std::string why = face_refusal({synthetic_face(offline::Face::z_up, chips), edge});
  EXPECT_NE(why.find("edge.csv: sensor1 accel reads"), std::string::npos) << why;
  EXPECT_NE(why.find("not lying on a large face"), std::string::npos) << why;
  // Propped up: z still 0.9 g, but x 0.3 g.
  const double a = std::asin(0.3);
  offline::FaceRecording propped{offline::Face::z_up, "propped.csv",
                                 synthetic_samples({kG * std::sin(a), 0.0, kG * std::cos(a)}, chips, 20)};
  const std::string tilted = face_refusal({propped, synthetic_face(offline::Face::z_down, chips)});
  EXPECT_NE(tilted.find("propped.csv: sensor1 accel reads x"), std::string::npos) << tilted;
}

TEST(FaceFit, RefusesTheSameFaceTwiceAndSwappedFacesNamingTheFiles) {
  const std::array<Chip, 2> chips = chips_with_z_errors();
  offline::FaceRecording up_again = synthetic_face(offline::Face::z_up, chips);
  up_again.face = offline::Face::z_down;
  up_again.source = "again.csv";
  const std::string same = face_refusal({synthetic_face(offline::Face::z_up, chips), up_again});
  EXPECT_NE(same.find("in face_z-up.csv (z-up) and"), std::string::npos) << same;
  EXPECT_NE(same.find("in again.csv (z-down), the same sign"), std::string::npos) << same;

  offline::FaceRecording up = synthetic_face(offline::Face::z_down, chips);
  offline::FaceRecording down = synthetic_face(offline::Face::z_up, chips);
  up.face = offline::Face::z_up;
  down.face = offline::Face::z_down;
  const std::string swapped = face_refusal({up, down});
  EXPECT_NE(swapped.find("sensor1 accel z: the faces give sign -1"), std::string::npos) << swapped;
  EXPECT_NE(swapped.find("face_z-down.csv as z-up"), std::string::npos) << swapped;
  EXPECT_NE(swapped.find("needs sign +1"), std::string::npos) << swapped;
}

TEST(FaceFit, RefusesAFaceWithFailedTransfers) {
  const std::array<Chip, 2> chips = chips_with_z_errors();
  offline::FaceRecording down = synthetic_face(offline::Face::z_down, chips);
  down.samples[4].sensor[0].ok = false;
  const std::string why = face_refusal({synthetic_face(offline::Face::z_up, chips), down});
  EXPECT_NE(why.find("face_z-down.csv: 1 sample(s) with a failed transfer"), std::string::npos) << why;
}

TEST(FaceArgument, ParsesBothFacesAndRefusesGarbage) {
  const cubecal::FaceArg up = cubecal::parse_face_arg("z-up:dir/face:1.csv");
  EXPECT_EQ(up.face, offline::Face::z_up);
  EXPECT_EQ(up.path, "dir/face:1.csv");
  EXPECT_EQ(cubecal::parse_face_arg("z-down:f.csv").face, offline::Face::z_down);
  for (const char* bad : {"z-up", "z-up:", "x-up:f.csv", "up:f.csv", ":f.csv"}) {
    try {
      (void)cubecal::parse_face_arg(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("expected z-up:FILE or z-down:FILE"), std::string::npos) << e.what();
    }
  }
}

TEST(CalibrationToml, TheServiceLoaderReadsBackExactlyWhatWasWritten) {
  estimator::Calibration cal;
  cal.sensor[0].accel.axis[0] = {-1, 0.952381234567891, -0.3734512345678};
  cal.sensor[1].gyro.axis[2] = {-1, 1.0526315789, 0.0123456789012345};
  cal.sensor[1].accel.axis[1] = {1, 1.07, 0.2};
  std::ostringstream toml;
  cubecal::write_calibration_toml(toml, cal, "test\nsecond line");
  const std::string text = "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"timer\"\n" + toml.str();
  const config::Config cfg = config::parse_config(text, "cal.toml");
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t a = 0; a < 3; ++a) {
      for (auto triad : {&estimator::SensorCalibration::accel, &estimator::SensorCalibration::gyro}) {
        const auto& want = (cal.sensor[s].*triad).axis[a];
        const auto& got = (cfg.calibration.sensor[s].*triad).axis[a];
        EXPECT_EQ(got.sign, want.sign);
        EXPECT_EQ(got.scale, want.scale);
        EXPECT_EQ(got.offset, want.offset);
      }
    }
  }
}

TEST(PoseArgument, ParsesNegativeAnglesAndRefusesGarbage) {
  const cubecal::PoseArg a = cubecal::parse_pose_arg("-45:dir/pose:1.csv");
  EXPECT_EQ(a.phi_deg, -45.0);
  EXPECT_EQ(a.path, "dir/pose:1.csv");
  EXPECT_THROW((void)cubecal::parse_pose_arg("45"), std::invalid_argument);
  EXPECT_THROW((void)cubecal::parse_pose_arg("x:f.csv"), std::invalid_argument);
  EXPECT_THROW((void)cubecal::parse_pose_arg("120:f.csv"), std::invalid_argument);
  EXPECT_THROW((void)cubecal::parse_pose_arg("10:"), std::invalid_argument);
}

// Raw register values of a cube at rest at 0° (chip 1 of the commissioning report: x, y inverted,
// docs/physics.md §1) plus noise.
struct RawStream {
  std::mt19937_64 rng{3};
  std::normal_distribution<double> accel_noise{0.0, 2.0 / 0.061};   // 2 mg in LSB
  std::normal_distribution<double> gyro_noise{0.0, 0.2 / 8.75e-3};  // 0.2 dps in LSB
  void next(int16_t (&raw)[2][6], double accel_extra_lsb = 0, double drift_lsb = 0, double rate_lsb = 0) {
    for (auto& sensor : raw) {
      sensor[0] = static_cast<int16_t>(std::lround(accel_noise(rng) + accel_extra_lsb * accel_noise(rng) + drift_lsb));
      sensor[1] = static_cast<int16_t>(std::lround(-16393 + accel_noise(rng)));
      sensor[2] = static_cast<int16_t>(std::lround(400 + accel_noise(rng)));
      for (int a = 3; a < 6; ++a) sensor[a] = static_cast<int16_t>(std::lround(gyro_noise(rng) + (a == 5 ? rate_lsb : 0)));
    }
  }
};

TEST(Stillness, AcceptsACubeAtRestWithTheSensorsNoise) {
  cubecal::StillnessCheck check({});
  RawStream stream;
  int16_t raw[2][6];
  for (int i = 0; i < 2000; ++i) {
    stream.next(raw);
    ASSERT_FALSE(check.add(raw).has_value()) << *check.add(raw);
  }
  EXPECT_EQ(check.blocks_checked(), 10u);
  for (int i = 0; i < 50; ++i) {
    stream.next(raw);
    ASSERT_FALSE(check.add(raw).has_value());
  }
  EXPECT_FALSE(check.finish().has_value());
}

TEST(Stillness, JudgesTheLastPartialBlock) {
  cubecal::StillnessCheck check({});
  RawStream stream;
  int16_t raw[2][6];
  for (int i = 0; i < 200; ++i) {
    stream.next(raw);
    ASSERT_FALSE(check.add(raw).has_value());
  }
  for (int i = 0; i < 60; ++i) {
    stream.next(raw, 8.0);  // shaken in the last 0.3 s
    ASSERT_FALSE(check.add(raw).has_value());
  }
  const auto verdict = check.finish();
  ASSERT_TRUE(verdict.has_value());
  EXPECT_NE(verdict->find("standard deviation"), std::string::npos) << *verdict;
}

TEST(Stillness, RefusesVibrationASlowTurnAndARotation) {
  int16_t raw[2][6];
  {
    cubecal::StillnessCheck check({});
    RawStream stream;
    std::optional<std::string> verdict;
    for (int i = 0; i < 200 && !verdict; ++i) {
      stream.next(raw, 5.0);  // 10 mg of extra noise on x: a hand holding it
      verdict = check.add(raw);
    }
    ASSERT_TRUE(verdict.has_value());
    EXPECT_NE(verdict->find("sensor1 accel x: standard deviation"), std::string::npos) << *verdict;
  }
  {
    cubecal::StillnessCheck check({});
    RawStream stream;
    std::optional<std::string> verdict;
    // 1°/s: 17 mg on x per second, too slow for the variance, caught by the drift.
    for (int i = 0; i < 1000 && !verdict; ++i) {
      stream.next(raw, 0, i * (17.0 / 0.061) / 200.0);
      verdict = check.add(raw);
    }
    ASSERT_TRUE(verdict.has_value());
    EXPECT_NE(verdict->find("mean moved"), std::string::npos) << *verdict;
  }
  {
    cubecal::StillnessCheck check({});
    RawStream stream;
    std::optional<std::string> verdict;
    for (int i = 0; i < 200 && !verdict; ++i) {
      stream.next(raw, 0, 0, 10.0 / 8.75e-3);  // 10 dps about z
      verdict = check.add(raw);
    }
    ASSERT_TRUE(verdict.has_value());
    EXPECT_NE(verdict->find("gyro z: mean rate"), std::string::npos) << *verdict;
  }
}

}  // namespace
