// The i2c-dev bus without a bus: the open errors, the timeout's unit, the adapter's name, and
// what transfer() makes of the ioctl's answers. (CI has no /dev/i2c-*; on the Pi the driver's
// start-up is the integration test.) For the last, this executable stands in for the kernel:
// its own fstat() and ioctl() take the place of libc's for the code linked into it, and while
// a test arms them, /dev/null poses as an i2c-dev adapter whose I2C_RDWR answers as scripted.
#include "hw/linux_i2c_bus.hpp"

#include <gtest/gtest.h>

#include <dlfcn.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdarg>
#include <filesystem>
#include <fstream>
#include <string>

#include "hw/i2c_timing.hpp"

namespace {

// The scripted kernel: what I2C_RDWR on the posing device returns, and how many of the
// messages it lets happen (each read message of those gets 0xA5 bytes).
struct FakeI2cDev {
  bool armed = false;
  int rdwr_return = 0;  // the ioctl's return value
  int rdwr_errno = 0;   // errno when it returns -1
  unsigned messages_done = 0;
  unsigned rdwr_calls = 0;
};
FakeI2cDev g_i2c_dev;

}  // namespace

// /dev/null (1:3) as i2c-dev's adapter 7 (89:7). Both names: with _FILE_OFFSET_BITS=64 the
// header sends fstat() to fstat64().
template <typename Stat>
int posing_fstat(const char* name, int fd, Stat* st) {
  using Fstat = int (*)(int, Stat*);
  const auto real = reinterpret_cast<Fstat>(::dlsym(RTLD_NEXT, name));
  const int r = real(fd, st);
  if (r == 0 && g_i2c_dev.armed && S_ISCHR(st->st_mode) && st->st_rdev == makedev(1, 3)) st->st_rdev = makedev(89, 7);
  return r;
}
extern "C" int fstat(int fd, struct stat* st) noexcept { return posing_fstat("fstat", fd, st); }
extern "C" int fstat64(int fd, struct stat64* st) noexcept { return posing_fstat("fstat64", fd, st); }

extern "C" int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  if (g_i2c_dev.armed && request == I2C_TIMEOUT) return 0;
  if (g_i2c_dev.armed && request == I2C_RDWR) {
    ++g_i2c_dev.rdwr_calls;
    const auto* rdwr = static_cast<const i2c_rdwr_ioctl_data*>(arg);
    for (unsigned i = 0; i < g_i2c_dev.messages_done && i < rdwr->nmsgs; ++i) {
      const i2c_msg& m = rdwr->msgs[i];
      if (m.flags & I2C_M_RD) std::fill(m.buf, m.buf + m.len, uint8_t{0xA5});
    }
    if (g_i2c_dev.rdwr_return < 0) errno = g_i2c_dev.rdwr_errno;
    return g_i2c_dev.rdwr_return;
  }
  using Ioctl = int (*)(int, unsigned long, ...);
  static const auto real = reinterpret_cast<Ioctl>(::dlsym(RTLD_NEXT, "ioctl"));
  return real(fd, request, arg);
}

namespace cubed::hw {
namespace {

TEST(LinuxI2cBus, MissingDeviceNamesPathErrnoAndTheUsualCauses) {
  try {
    LinuxI2cBus bus("/dev/i2c-99", 10);
    FAIL() << "opened a device that does not exist";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/dev/i2c-99"), std::string::npos) << m;
    EXPECT_NE(m.find("No such file or directory"), std::string::npos) << m;
    EXPECT_NE(m.find("dtparam=i2c_arm=on"), std::string::npos) << m;
    EXPECT_NE(m.find("i2c-dev"), std::string::npos) << m;
    EXPECT_NE(m.find("group i2c"), std::string::npos) << m;
  }
}

TEST(LinuxI2cBus, ADeviceThatIsNotAnI2cAdapterIsRefusedAtOpen) {
  // /dev/null opens, but it is character device 1:3, not i2c-dev's major 89: refused before any
  // ioctl could be misread as an adapter's answer.
  try {
    LinuxI2cBus bus("/dev/null", 10);
    FAIL() << "accepted /dev/null as an I2C adapter";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "I2C bus /dev/null: not an i2c-dev character device (expected major 89, as /dev/i2c-N)");
  }
}

TEST(LinuxI2cBus, TheTimeoutIsAMultipleOfTheKernelsTenMillisecondUnit) {
  for (const uint32_t ms : {0u, 5u, 15u}) {
    try {
      LinuxI2cBus bus("/dev/i2c-1", ms);
      FAIL() << "accepted a timeout of " << ms << " ms";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("expected a positive multiple of 10 ms (the unit of I2C_TIMEOUT)"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(LinuxI2cBus, AdapterNameComesFromSysfsWithoutTheNewline) {
  const std::string root = std::string(::testing::TempDir()) + "/sysfs." + std::to_string(::getpid());
  std::filesystem::create_directories(root + "/bus/i2c/devices/i2c-1");
  std::ofstream(root + "/bus/i2c/devices/i2c-1/name") << "bcm2835 (i2c@7e804000)\n";
  EXPECT_EQ(read_i2c_adapter_name(root, 1), "bcm2835 (i2c@7e804000)");
  EXPECT_EQ(read_i2c_adapter_name(root, 13), "i2c-13 (name unreadable)");
  std::filesystem::remove_all(root);
}

class ScriptedI2cDev : public ::testing::Test {
 protected:
  void SetUp() override { g_i2c_dev = FakeI2cDev{.armed = true}; }
  void TearDown() override { g_i2c_dev = FakeI2cDev{}; }

  // A write of the sub-address and a 7-byte read, as the burst gives each die.
  int die_transaction(LinuxI2cBus& bus) {
    sub_ = 0xA7;
    data_.fill(0x11);
    I2cMessage m[2] = {{0x1D, 0, 1, &sub_}, {0x1D, I2cMessage::kRead, 7, data_.data()}};
    return bus.transfer(m);
  }

  uint8_t sub_ = 0;
  std::array<uint8_t, 7> data_{};
};

TEST_F(ScriptedI2cDev, ATransferOfEveryMessageSucceeds) {
  LinuxI2cBus bus("/dev/null", 10);
  g_i2c_dev.rdwr_return = 2;
  g_i2c_dev.messages_done = 2;
  EXPECT_EQ(die_transaction(bus), 0);
  EXPECT_EQ(g_i2c_dev.rdwr_calls, 1u) << "one ioctl per transfer";
  EXPECT_EQ(data_[0], 0xA5) << "the read's bytes are the adapter's";
}

// i2c_transfer() returns the number of messages it did; an adapter driver that stops part-way
// returns that count, and the read that never happened keeps the caller's bytes.
TEST_F(ScriptedI2cDev, AnAdapterThatDidFewerMessagesThanAskedIsABusError) {
  LinuxI2cBus bus("/dev/null", 10);
  for (const int done : {1, 0}) {
    g_i2c_dev.rdwr_return = done;
    g_i2c_dev.messages_done = static_cast<unsigned>(done);
    EXPECT_EQ(die_transaction(bus), -EIO) << done << " of 2 messages";
    EXPECT_EQ(data_[0], 0x11) << "the read never happened";
  }
}

TEST_F(ScriptedI2cDev, AFailedIoctlIsItsErrno) {
  LinuxI2cBus bus("/dev/null", 10);
  g_i2c_dev.rdwr_return = -1;
  g_i2c_dev.rdwr_errno = EREMOTEIO;
  EXPECT_EQ(die_transaction(bus), -EREMOTEIO);
  g_i2c_dev.rdwr_errno = ETIMEDOUT;
  EXPECT_EQ(die_transaction(bus), -ETIMEDOUT);
}

TEST(I2cTiming, BurstFiguresAt400kHz) {
  uint8_t b[7] = {};
  I2cMessage burst[10];
  for (int d = 0; d < 4; ++d) {
    burst[2 * d] = {0x6B, 0, 1, b};
    burst[2 * d + 1] = {0x6B, I2cMessage::kRead, 7, b};
  }
  burst[8] = {0x6B, 0, 1, b};
  burst[9] = {0x6B, I2cMessage::kRead, 1, b};
  const I2cWireCount with = i2c_wire_count(burst);
  EXPECT_EQ(with.bytes, 44u);
  EXPECT_EQ(with.conditions, 11u);
  EXPECT_EQ(i2c_wire_time_ns(with, 400'000), 1'017'500);
  EXPECT_EQ(i2c_wire_time_ns(std::span<const I2cMessage>(burst, 8), 400'000), 922'500);
  // address + sub-address = 18 bits, START + STOP = 2.
  EXPECT_EQ(i2c_wire_time_ns(std::span<const I2cMessage>(burst, 1), 400'000), 20 * 2'500);
}

}  // namespace
}  // namespace cubed::hw
