// balancer.toml's drop-ins (balancer.toml.d/*.toml), read as cubed.toml's are: by the balancer,
// by its --safe-off (which must see pins a drop-in moved), and by cube-bridge for bridge.toml.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "balancer_config.hpp"
#include "config/config_error.hpp"

namespace cubed::test {
namespace {

namespace fs = std::filesystem;

// A balancer.toml in a directory of its own, with drop-ins written beside it.
struct ConfigDir {
  explicit ConfigDir(const std::string& what)
      : dir(fs::temp_directory_path() / ("balancer_dropins." + what + "." + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir / "balancer.toml.d");
  }
  ~ConfigDir() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = name == "balancer.toml" ? dir / name : dir / "balancer.toml.d" / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string main() const { return (dir / "balancer.toml").string(); }
  fs::path dir;
};

TEST(BalancerDropins, ALaterFileOverridesKeyByKey) {
  const ConfigDir d("override");
  d.write("balancer.toml", "[gains]\nk_phi = -10.0\nk_phi_dot = -1.0\n");
  d.write("50-gains.toml", "[gains]\nk_phi = -12.5\n");
  d.write("60-more.toml", "[gains]\nk_wheel = -0.002\n");
  d.write("README", "not configuration");
  d.write("40-old.toml.dpkg-old", "[gains]\nk_phi = 999\n");
  const balancer::BalancerConfig c = balancer::load_balancer_config(d.main());
  EXPECT_EQ(c.gains.k_phi, -12.5);
  EXPECT_EQ(c.gains.k_phi_dot, -1.0) << "kept from the main file";
  EXPECT_EQ(c.gains.k_wheel, -0.002);
}

TEST(BalancerDropins, AnErrorNamesTheDropInThatSetTheKey) {
  const ConfigDir d("error");
  d.write("balancer.toml", "[gains]\nk_phi = -10.0\n");
  const std::string bad = d.write("50-gains.toml", "[gains]\n\nk_phi = -5000.0\n");
  try {
    (void)balancer::load_balancer_config(d.main());
    FAIL() << "a gain out of range in a drop-in was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ":3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gains.k_phi"), std::string::npos) << e.what();
  }
}

// The safe-off drives the pins the balancer would have used: a drop-in that makes the actuator
// the cube's, or moves its enable line, is read by it too.
TEST(BalancerDropins, TheSafeOffReadsThemAsTheBalancerDoes) {
  const ConfigDir d("safe_off");
  d.write("balancer.toml", "[actuator]\nkind = \"simulator\"\n[actuator.hardware]\nenable_line = 17\n");
  EXPECT_FALSE(balancer::read_safe_off_config(d.main()).hardware) << "the main file alone: the simulator";
  d.write("70-cube.toml", "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\nenable_line = 22\n");
  const balancer::SafeOffConfig c = balancer::read_safe_off_config(d.main());
  EXPECT_TRUE(c.hardware);
  EXPECT_EQ(c.params.enable_line, 22U);
  EXPECT_TRUE(c.problems.empty()) << c.problems.front();
}

TEST(BalancerDropins, ABrokenDropInIsReadLineByLine) {
  const ConfigDir d("broken");
  d.write("balancer.toml", "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\nenable_line = 17\n");
  const std::string bad = d.write("70-cube.toml", "[actuator.hardware]\nenable_line = 22 22\nbrake_line = 27\n");
  const balancer::SafeOffConfig c = balancer::read_safe_off_config(d.main());
  ASSERT_EQ(c.problems.size(), 1U);
  EXPECT_NE(c.problems[0].find(bad + ":2:"), std::string::npos) << c.problems[0];
  EXPECT_NE(c.problems[0].find("line 2 ignored"), std::string::npos) << c.problems[0];
  EXPECT_TRUE(c.hardware);
  EXPECT_EQ(c.params.brake_line, 27U) << "the rest of the drop-in was read";
  EXPECT_EQ(c.params.enable_line, 17U) << "the main file's, the drop-in's line being dropped";
}

// A file that says nothing of the actuator, read whole, is the simulator's; once a drop-in had
// to lose a line, the line lost may have said "hardware": the cube's motor may be there.
TEST(BalancerDropins, AKindLeftOutWhereALineWasLostIsTheCube) {
  const ConfigDir d("lost_kind");
  d.write("balancer.toml", "[gains]\nk_phi = -10.0\n");
  EXPECT_FALSE(balancer::read_safe_off_config(d.main()).hardware);
  d.write("70-cube.toml", "[actuator\nkind = \"hardware\"\n");
  const balancer::SafeOffConfig c = balancer::read_safe_off_config(d.main());
  EXPECT_TRUE(c.hardware);
  EXPECT_FALSE(c.problems.empty());
}

}  // namespace
}  // namespace cubed::test
