// decode.hpp is pure: the edge values of the two's complement range, the datasheet scale,
// saturation and the STATUS bits; and the consistency of the configuration table.
#include "lsm9ds0/decode.hpp"

#include "lsm9ds0/config_table.hpp"

#include <gtest/gtest.h>

namespace cubed::lsm9ds0 {
namespace {

TEST(Decode, LittleEndianTwosComplementEdgeValues) {
  EXPECT_EQ(decode_le16(0x00, 0x80), -32768);
  EXPECT_EQ(decode_le16(0xFF, 0xFF), -1);
  EXPECT_EQ(decode_le16(0x00, 0x00), 0);
  EXPECT_EQ(decode_le16(0xFF, 0x7F), 32767);
  EXPECT_EQ(decode_le16(0x34, 0x12), 0x1234);
  const uint8_t out[6] = {0x00, 0x80, 0xFF, 0xFF, 0xFF, 0x7F};
  const auto xyz = decode_xyz(out);
  EXPECT_EQ(xyz[0], -32768);
  EXPECT_EQ(xyz[1], -1);
  EXPECT_EQ(xyz[2], 32767);
}

TEST(Decode, DatasheetScaleIntoSi) {
  EXPECT_DOUBLE_EQ(accel_mps2_from_raw(0), 0.0);
  EXPECT_NEAR(accel_mps2_from_raw(1), 0.061e-3 * 9.80665, 1e-15);
  EXPECT_NEAR(accel_mps2_from_raw(-32768), -32768 * 0.061e-3 * 9.80665, 1e-9);  // -1.999 g
  EXPECT_NEAR(accel_mps2_from_raw(32767), 19.6, 0.01);
  EXPECT_NEAR(gyro_rad_s_from_raw(1), 8.75e-3 * 3.141592653589793 / 180.0, 1e-15);
  EXPECT_NEAR(gyro_rad_s_from_raw(-32768), -32768 * 8.75e-3 * 3.141592653589793 / 180.0, 1e-9);  // -286.7 dps
  EXPECT_NEAR(gyro_rad_s_from_raw(32767) * 180 / 3.141592653589793, 286.7, 0.1);
}

TEST(Decode, SaturationNearFullScale) {
  EXPECT_FALSE(is_saturated({0, -1, 31999}));
  EXPECT_FALSE(is_saturated({-31999, 0, 0}));
  EXPECT_TRUE(is_saturated({0, 32000, 0}));
  EXPECT_TRUE(is_saturated({0, 0, -32000}));
  EXPECT_TRUE(is_saturated({-32768, 0, 0}));
  EXPECT_TRUE(is_saturated({0, 0, 32767}));
}

TEST(Decode, StatusBits) {
  EXPECT_FALSE(decode_status(0x00).fresh);
  EXPECT_FALSE(decode_status(0x00).overrun);
  EXPECT_TRUE(decode_status(0x08).fresh);
  EXPECT_FALSE(decode_status(0x08).overrun);
  EXPECT_TRUE(decode_status(0x88).fresh);
  EXPECT_TRUE(decode_status(0x88).overrun);
  EXPECT_FALSE(decode_status(0x77).fresh) << "per-axis bits alone are not ZYXDA";
  EXPECT_FALSE(decode_status(0x77).overrun);
}

TEST(ConfigTable, EveryEntryIsConsistentAndCoversTheRequiredSettings) {
  for (unsigned s = 0; s < 2; ++s) {
    for (const RegisterSetting& e : config_table(s)) {
      EXPECT_EQ(e.set_bits & e.clear_bits, 0) << e.name;
      EXPECT_TRUE(matches(e, value_to_write(e))) << e.name;
    }
  }
  EXPECT_EQ(accel_odr_hz(config_table(0)[6].set_bits), 200.0);
  EXPECT_EQ(accel_odr_hz(config_table(1)[6].set_bits), 400.0);
  EXPECT_EQ(gyro_odr_hz(config_table(0)[0].set_bits), 380.0);
  EXPECT_EQ(gyro_odr_hz(config_table(1)[0].set_bits), 380.0);
  EXPECT_EQ(kAutoIncrement, 0x80);
}

TEST(Registers, OutputDataRatesDecodeAsTheDatasheetTablesSay) {
  // CTRL_REG1_G: DR in bits 7:6, PD in bit 3 (power-down when 0).
  const double gyro[4] = {95.0, 190.0, 380.0, 760.0};
  for (uint8_t dr = 0; dr < 4; ++dr) {
    const auto reg = static_cast<uint8_t>(dr << 6 | ctrl1_g::PD);
    EXPECT_EQ(gyro_odr_hz(reg), gyro[dr]) << "DR " << int(dr);
    EXPECT_EQ(gyro_odr_hz(static_cast<uint8_t>(dr << 6)), 0.0) << "powered down, DR " << int(dr);
  }
  EXPECT_EQ(gyro_odr_hz(ctrl1_g::DR_380HZ | ctrl1_g::PD), 380.0);
  // CTRL_REG1_XM: AODR in bits 7:4, 0000 power-down, 1011-1111 not a rate.
  EXPECT_EQ(accel_odr_hz(0), 0.0);
  EXPECT_EQ(accel_odr_hz(0b0001'0000), 3.125);
  EXPECT_EQ(accel_odr_hz(ctrl1_xm::AODR_200HZ), 200.0);
  EXPECT_EQ(accel_odr_hz(ctrl1_xm::AODR_400HZ), 400.0);
  EXPECT_EQ(accel_odr_hz(0b1010'0000), 1600.0);
  EXPECT_EQ(accel_odr_hz(0b1011'0000), 0.0);
}

}  // namespace
}  // namespace cubed::lsm9ds0
