// balancer.toml's drop-ins (balancer.toml.d/*.toml), read as cubed.toml's are: by the balancer,
// by its --safe-off (which must see pins a drop-in moved), and by cube-bridge for bridge.toml.
// And the pins the merged file drives: one pin, one use, cubed's data-ready input included.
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

constexpr const char* kHardware =
    "[actuator]\nkind = \"hardware\"\n[actuator.hardware]\nwheel_speed_path = \"/sys/bus/x/speed\"\n"
    "enable_chip = \"gpiochip0\"\nenable_line = 22\nbrake_chip = \"gpiochip0\"\nbrake_line = 27\n";

std::string refusal(const std::string& path) {
  try {
    (void)balancer::load_balancer_config(path);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(BalancerPins, TheEnableTheBrakeAndTheHeartbeatAreThreeLines) {
  const ConfigDir d("pins");
  d.write("balancer.toml", kHardware);
  EXPECT_EQ(refusal(d.main()), "") << "22 and 27";
  const std::string same = d.write("70-brake.toml", "[actuator.hardware]\nbrake_chip = \"/dev/gpiochip0\"\nbrake_line = 22\n");
  std::string why = refusal(d.main());
  EXPECT_NE(why.find("actuator.hardware.brake_line"), std::string::npos) << why;
  EXPECT_NE(why.find("enable_line"), std::string::npos) << why;
  EXPECT_NE(why.find("one pin, one use"), std::string::npos) << why;
  fs::remove(same);
  d.write("70-heartbeat.toml", "[actuator.hardware]\nheartbeat_chip = \"gpiochip0\"\nheartbeat_line = 27\n");
  why = refusal(d.main());
  EXPECT_NE(why.find("actuator.hardware.heartbeat_line"), std::string::npos) << why;
  EXPECT_NE(why.find("brake_line"), std::string::npos) << why;
}

// cubed.toml beside balancer.toml (as in /etc/cubed): its data-ready input is not an output.
TEST(BalancerPins, CubedsDataReadyLineIsNotAnOutput) {
  const ConfigDir d("pins_cubed");
  d.write("balancer.toml", std::string(kHardware) + "heartbeat_line = 17\n");
  EXPECT_EQ(refusal(d.main()), "") << "no cubed.toml here: nothing to compare with";
  const std::string cubed = (d.dir / "cubed.toml").string();
  std::ofstream(cubed) << "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"gpio\"\nchip = \"gpiochip0\"\nline = 17\n";
  const std::string why = refusal(d.main());
  EXPECT_NE(why.find("actuator.hardware.heartbeat_line"), std::string::npos) << why;
  EXPECT_NE(why.find(cubed + "'s data_ready.line"), std::string::npos) << why;
  // On another chip it is another pin.
  std::ofstream(cubed) << "[bus]\nkind = \"fake\"\n[data_ready]\nkind = \"gpio\"\nchip = \"gpiochip1\"\nline = 17\n";
  EXPECT_EQ(refusal(d.main()), "");
}

}  // namespace
}  // namespace cubed::test
