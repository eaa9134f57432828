// cube-balancer-lqr as the README's "Tune" step runs it: the design for the plant cubeid
// identified (cubed's config with its drop-ins, or the model drop-in alone), written as the
// balancer's drop-in 50-gains.toml, which cube-balancer then reads; and its refusals.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "balancer_config.hpp"
#include "command.hpp"
#include "config_copy.hpp"

namespace cubed::test {
namespace {

namespace fs = std::filesystem;

struct Dir {
  explicit Dir(const std::string& what)
      : path(fs::temp_directory_path() / ("lqr_cli." + what + "." + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~Dir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
  fs::path path;
};

std::string lqr() { return CUBE_BALANCER_LQR_EXE; }

// "k_phi = -12.0443" → -12.0443, from the tool's output.
double printed(const std::string& output, const std::string& key) {
  const std::size_t at = output.find("\n" + key + " = ");
  if (at == std::string::npos) return NAN;
  return std::stod(output.substr(at + key.size() + 4));
}

// A table as cubeid fit writes it (60-model.toml): a cube 10 % heavier than the simulator's.
constexpr const char* kModelDropIn =
    "# Written by cubeid fit\n[estimator.model]\ninertia_kg_m2 = 0.0156719\nmass_distance_kg_m = 0.1749\n"
    "pivot_friction_nm_s = 0.001\nwheel_friction_nm_s = 5e-05\n";

TEST(LqrCli, TheIdentifiedModelInCubedsConfigGivesTheSimulatorsDesignForTheSamePlant) {
  // config/sim.toml's [estimator.model] holds the simulated plant's own J, m l and frictions.
  const CommandRun sim = run_command(lqr() + " --config " + source_dir() + "/config/sim.toml");
  const CommandRun model = run_command(lqr() + " --model " + source_dir() + "/config/sim.toml --wheel-inertia 6e-4");
  ASSERT_EQ(sim.status, 0) << sim.output;
  ASSERT_EQ(model.status, 0) << model.output;
  for (const char* key : {"k_phi", "k_phi_dot", "k_wheel"}) {
    EXPECT_NEAR(printed(model.output, key), printed(sim.output, key), 1e-4 * std::fabs(printed(sim.output, key))) << key;
  }
  for (const char* what : {"pole z = ", "gain margin: stable for the gains scaled by", "phase margin: ",
                           "from 1 deg at rest: peak torque"}) {
    EXPECT_NE(model.output.find(what), std::string::npos) << what << " in:\n" << model.output;
  }
}

TEST(LqrCli, TheModelDropInAloneIsWrittenAsTheBalancersDropInThatCubeBalancerReads) {
  const Dir d("write");
  const std::string model = d.write("60-model.toml", kModelDropIn);
  const std::string balancer = (d.path / "balancer.toml").string();
  fs::copy_file(source_dir() + "/config/balancer.toml", balancer);
  const CommandRun r =
      run_command(lqr() + " --model " + model + " --wheel-inertia 6e-4 --write --balancer-config " + balancer);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string dropin = balancer + ".d/50-gains.toml";
  ASSERT_TRUE(fs::exists(dropin)) << r.output;
  EXPECT_NE(r.output.find("Wrote " + dropin), std::string::npos) << r.output;
  EXPECT_NE(read_text(dropin).find(model), std::string::npos) << "the drop-in says what it was designed for";

  const auto shipped = balancer::load_balancer_config(source_dir() + "/config/balancer.toml");
  const auto loaded = balancer::load_balancer_config(balancer);
  EXPECT_DOUBLE_EQ(loaded.gains.k_phi, printed(r.output, "k_phi"));
  EXPECT_DOUBLE_EQ(loaded.gains.k_phi_dot, printed(r.output, "k_phi_dot"));
  EXPECT_DOUBLE_EQ(loaded.gains.k_wheel, printed(r.output, "k_wheel"));
  EXPECT_GT(std::fabs(loaded.gains.k_phi - shipped.gains.k_phi), 0.01 * std::fabs(shipped.gains.k_phi))
      << "a heavier cube needs other gains";

  const CommandRun check = run_command(std::string(CUBE_BALANCER_EXE) + " --check-config " + balancer);
  EXPECT_EQ(check.status, 0) << check.output;

  // Designed again: the drop-in is replaced, not appended to.
  ASSERT_EQ(run_command(lqr() + " --model " + model + " --wheel-inertia 6e-4 --write --balancer-config " + balancer).status, 0);
  const std::string text = read_text(dropin);
  EXPECT_EQ(text.find("[gains]"), text.rfind("[gains]")) << text;
}

TEST(LqrCli, RefusesWhatItCannotDesignForAndSaysWhy) {
  const Dir d("refuse");
  // cubed's own config has no simulator plant: naming the table and the option to use.
  const CommandRun no_plant = run_command(lqr() + " --config " + source_dir() + "/config/cubed.toml");
  EXPECT_EQ(no_plant.status, 1) << no_plant.output;
  EXPECT_NE(no_plant.output.find("[sim.plant]"), std::string::npos) << no_plant.output;
  EXPECT_NE(no_plant.output.find("--model"), std::string::npos) << no_plant.output;
  // The wheel's inertia is not identified: it must be given.
  const std::string model = d.write("60-model.toml", kModelDropIn);
  const CommandRun no_wheel = run_command(lqr() + " --model " + model);
  EXPECT_EQ(no_wheel.status, 2) << no_wheel.output;
  EXPECT_NE(no_wheel.output.find("--wheel-inertia"), std::string::npos) << no_wheel.output;
  // A value the service would refuse is refused with the file and the key.
  const std::string bad = d.write("bad.toml", "[estimator.model]\ninertia_kg_m2 = -0.01\n");
  const CommandRun refused = run_command(lqr() + " --model " + bad + " --wheel-inertia 6e-4");
  EXPECT_EQ(refused.status, 1) << refused.output;
  EXPECT_NE(refused.output.find(bad), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("inertia_kg_m2"), std::string::npos) << refused.output;
  // A file without the table.
  const std::string other = d.write("other.toml", "[gains]\nk_phi = -1\n");
  const CommandRun no_table = run_command(lqr() + " --model " + other + " --wheel-inertia 6e-4 --write "
                                          "--balancer-config " + (d.path / "balancer.toml").string());
  EXPECT_EQ(no_table.status, 1) << no_table.output;
  EXPECT_NE(no_table.output.find("[estimator.model]"), std::string::npos) << no_table.output;
  EXPECT_FALSE(fs::exists(d.path / "balancer.toml.d")) << "nothing written";
}

}  // namespace
}  // namespace cubed::test
