// GpioOutput (the motor driver's enable, the brake), its own sources compiled against the
// double of the libgpiod C API the build found (tests/hw/fake_gpiod_v1.cpp or _v2.cpp): the
// output request, inactive from the start; set(); inactive again before the release; errors
// that name the consumer, the chip, the line and the cause. No GPIO chip needed.
#include <gtest/gtest.h>

#include <cerrno>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fake_gpiod.hpp"
#include "gpio_output.hpp"

namespace cubed::balancer {
namespace {

namespace fake = cubed::test::fake_gpiod;

const std::vector<fake::Chip> kPi4Chips = {{"/dev/gpiochip0", "gpiochip0", "pinctrl-bcm2711", 58},
                                           {"/dev/gpiochip1", "gpiochip1", "raspberrypi-exp-gpio", 8}};

std::string open_error(const std::string& chip, unsigned line, const std::string& consumer) {
  try {
    GpioOutput out(chip, line, false, consumer);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(GpioOutput, RequestsAnOutputThatStartsInactive) {
  fake::reset(kPi4Chips);
  GpioOutput out("pinctrl-bcm2711", 4, false, "cube-balancer enable");
  EXPECT_EQ(out.name(), "gpiochip0:4");
  const fake::Record& r = fake::record();
  EXPECT_EQ(r.requests, 1);
  EXPECT_EQ(r.offset, 4u);
  EXPECT_EQ(r.consumer, "cube-balancer enable");
  EXPECT_EQ(r.direction, fake::Direction::output);
  EXPECT_EQ(r.edge, fake::EdgeDetection::none);
  EXPECT_FALSE(r.active_low);
  EXPECT_EQ(r.initial_value, 0) << "inactive from the request on, never a glitch to active";
  EXPECT_EQ(r.configs_alive, 0) << "the settings and configs are freed once the request is made";
}

TEST(GpioOutput, ActiveLowIsTheLinesNotTheCallers) {
  fake::reset(kPi4Chips);
  GpioOutput out("gpiochip0", 27, true, "cube-balancer brake");
  EXPECT_TRUE(fake::record().active_low);
  EXPECT_EQ(fake::record().initial_value, 0) << "logically inactive: high on an active-low line";
  ASSERT_TRUE(out.set(true));
  EXPECT_EQ(fake::record().value, 1) << "set() speaks logical levels; the kernel inverts";
}

TEST(GpioOutput, SetsTheValueAndLeavesItInactiveWhenReleased) {
  fake::reset(kPi4Chips);
  {
    GpioOutput out("/dev/gpiochip0", 4, false, "cube-balancer enable");
    ASSERT_TRUE(out.set(true));
    EXPECT_EQ(fake::record().value, 1);
    ASSERT_TRUE(out.set(false));
    EXPECT_EQ(fake::record().value, 0);
    ASSERT_TRUE(out.set(true));
    EXPECT_EQ(fake::record().values_set, 3);
  }
  EXPECT_EQ(fake::record().value_at_release, 0) << "set inactive before the release";
  EXPECT_EQ(fake::record().releases, 1);
  EXPECT_EQ(fake::record().chips_open, 0);
  EXPECT_EQ(fake::record().objects_alive, 0) << "every libgpiod object freed";
}

TEST(GpioOutput, ErrorsNameTheConsumerTheChipTheLineAndTheCause) {
  fake::reset(kPi4Chips);
  EXPECT_EQ(open_error("/dev/gpiochip9", 4, "cube-balancer brake"),
            "cube-balancer brake: cannot open GPIO chip by path /dev/gpiochip9: No such file or directory (is the "
            "user in group gpio?)");
  EXPECT_EQ(open_error("pinctrl-rp1", 4, "cube-balancer brake"),
            "cube-balancer brake: cannot open GPIO chip by label 'pinctrl-rp1': No such file or directory (is the "
            "user in group gpio?)");
  EXPECT_EQ(open_error("gpiochip1", 9, "cube-balancer brake"),
            "cube-balancer brake: line 9 does not exist on gpiochip1 [raspberrypi-exp-gpio] (8 lines)");
  {
    GpioOutput enable("gpiochip0", 4, false, "cube-balancer enable");
    EXPECT_EQ(open_error("gpiochip0", 4, "cube-balancer brake"),
              "cube-balancer brake: cannot request gpiochip0:4 as an output: Device or resource busy (used by "
              "another consumer? see gpioinfo)");
  }
  fake::Options denied;
  denied.request_errno = EPERM;
  fake::reset(kPi4Chips, denied);
  EXPECT_EQ(open_error("gpiochip0", 4, "cube-balancer enable"),
            "cube-balancer enable: cannot request gpiochip0:4 as an output: Operation not permitted (used by another "
            "consumer? see gpioinfo)");
  EXPECT_EQ(fake::record().chips_open, 0) << "every failed open closed its chip";
  EXPECT_EQ(fake::record().objects_alive, 0);
}

TEST(GpioOutput, TheBiasReachesTheRequest) {
  const std::pair<GpioBias, fake::Bias> cases[] = {{GpioBias::as_is, fake::Bias::as_is},
                                                   {GpioBias::disabled, fake::Bias::disabled},
                                                   {GpioBias::pull_down, fake::Bias::pull_down},
                                                   {GpioBias::pull_up, fake::Bias::pull_up}};
  for (const auto& [bias, expected] : cases) {
    fake::reset(kPi4Chips);
    GpioOutput out("gpiochip0", 4, false, "cube-balancer enable", bias);
    EXPECT_EQ(fake::record().bias, expected) << "libgpiod " << fake::kApi << ", bias " << static_cast<int>(bias);
    EXPECT_EQ(fake::line_state("/dev/gpiochip0", 4).bias, expected) << "the pin's pull, as the kernel set it";
  }
}

TEST(GpioOutput, AnInitialActiveLevelComesWithTheRequestAndIsKeptAtTheRelease) {
  fake::reset(kPi4Chips);
  {
    GpioOutput brake("gpiochip0", 5, true, "cube-balancer brake", GpioBias::as_is, true);
    EXPECT_EQ(fake::record().initial_value, 1) << "active from the request on, no glitch through inactive";
    EXPECT_EQ(fake::record().values_set, 0);
    EXPECT_EQ(fake::line_state("/dev/gpiochip0", 5).level, 0) << "active-low: active is low";
    ASSERT_TRUE(brake.set(false));
    EXPECT_EQ(fake::line_state("/dev/gpiochip0", 5).level, 1);
  }
  EXPECT_EQ(fake::record().value_at_release, 1) << "set back to the level it was requested with";
  const fake::LineState released = fake::line_state("/dev/gpiochip0", 5);
  EXPECT_TRUE(released.output) << "a released output stays an output (Raspberry Pi pinctrl)";
  EXPECT_EQ(released.level, 0) << "... driving its last level";
  EXPECT_EQ(released.holder_pid, 0);
}

}  // namespace
}  // namespace cubed::balancer
