// LSM9DS0 register map: the two I²C devices of one chip (gyro die "G", accel/mag die "XM"),
// the bit fields the driver uses, and the datasheet sensitivities.
// Source: ST LSM9DS0 datasheet (DocID024763): the I²C interface section (sub-address and
// auto-increment), the register mapping table (addresses, defaults), the register description
// (bit fields, named below by register) and the mechanical characteristics table
// (sensitivities). Section numbers are not cited because they were not checked against the PDF
// here; the register and field names are the datasheet's.
// Layout modelled on PX4's src/drivers/imu/st/*/ST_*_Registers.hpp.
#pragma once

#include <cstdint>

namespace cubed::lsm9ds0 {

// I²C interface: sub-address bit 7 set = auto-increment over a multi-byte read. (0xC0 is the SPI
// form, where bit 6 is the auto-increment flag and bit 7 the read flag: not used on I²C.)
inline constexpr uint8_t kAutoIncrement = 0x80;

// Default 7-bit addresses (I²C interface section; Adafruit breakout: SDO_G / SDO_XM high).
inline constexpr uint16_t kGyroAddressSdoHigh = 0x6B;
inline constexpr uint16_t kGyroAddressSdoLow = 0x6A;
inline constexpr uint16_t kAccelAddressSdoHigh = 0x1D;
inline constexpr uint16_t kAccelAddressSdoLow = 0x1E;

// The chip's two I²C devices: the gyroscope die (G) and the accelerometer/magnetometer die (XM).
enum class Die : uint8_t { gyro = 0, accel = 1 };

// Gyroscope die registers (register mapping table).
enum class GyroRegister : uint8_t {
  WHO_AM_I_G = 0x0F,    // reads kGyroWhoAmI
  CTRL_REG1_G = 0x20,   // DR1 DR0 BW1 BW0 PD Zen Xen Yen
  CTRL_REG2_G = 0x21,   // high-pass filter mode / cut-off
  CTRL_REG3_G = 0x22,   // interrupt / DRDY_G routing
  CTRL_REG4_G = 0x23,   // BDU BLE FS1 FS0 - ST1 ST0 SIM
  CTRL_REG5_G = 0x24,   // BOOT FIFO_EN - HPen INT1_Sel1..0 Out_Sel1..0
  STATUS_REG_G = 0x27,  // ZYXOR ZOR YOR XOR ZYXDA ZDA YDA XDA
  OUT_X_L_G = 0x28,     // X, Y, Z as little-endian pairs up to 0x2D
  OUT_Z_H_G = 0x2D,
};

// Accelerometer/magnetometer die registers (register mapping table).
enum class AccelRegister : uint8_t {
  WHO_AM_I_XM = 0x0F,     // reads kAccelWhoAmI
  INT_CTRL_REG_M = 0x12,  // XMIEN YMIEN ZMIEN PP_OD IEA IEL 4D MIEN (pin polarity, push-pull)
  CTRL_REG0_XM = 0x1F,    // BOOT FIFO_EN WTM_EN - - HP_Click HPIS1 HPIS2
  CTRL_REG1_XM = 0x20,    // AODR3..0 BDU AZEN AYEN AXEN
  CTRL_REG2_XM = 0x21,    // ABW1 ABW0 AFS2..0 AST1 AST0 SIM
  CTRL_REG3_XM = 0x22,    // INT1_XM routing: P1_BOOT P1_TAP P1_INT1 P1_INT2 P1_INTM P1_DRDYA P1_DRDYM P1_EMPTY
  CTRL_REG4_XM = 0x23,    // INT2_XM routing
  CTRL_REG5_XM = 0x24,    // TEMP_EN M_RES M_ODR LIR2 LIR1 (magnetometer, unused)
  CTRL_REG6_XM = 0x25,    // MFS (magnetometer, unused)
  CTRL_REG7_XM = 0x26,    // AHPM1..0 AFDS - - MLP MD1..0
  STATUS_REG_A = 0x27,    // ZYXAOR ZAOR YAOR XAOR ZYXADA ZADA YADA XADA
  OUT_X_L_A = 0x28,       // X, Y, Z as little-endian pairs up to 0x2D
  OUT_Z_H_A = 0x2D,
};

inline constexpr uint8_t kGyroWhoAmI = 0xD4;   // WHO_AM_I_G
inline constexpr uint8_t kAccelWhoAmI = 0x49;  // WHO_AM_I_XM

// STATUS_REG_G / STATUS_REG_A bits (same layout on both dies).
namespace status {
inline constexpr uint8_t ZYXDA = 1u << 3;  // new X, Y and Z data available
inline constexpr uint8_t ZYXOR = 1u << 7;  // a conversion overwrote data that had not been read
}  // namespace status

// CTRL_REG1_G.
namespace ctrl1_g {
// Output data rate: 00 = 95, 01 = 190, 10 = 380, 11 = 760 Hz (the rates the service does not
// configure are not named here).
inline constexpr uint8_t DR_MASK = 0b1100'0000;
inline constexpr uint8_t DR_380HZ = 0b1000'0000;
// Bandwidth (cut-off) at 380 Hz ODR (CTRL_REG1_G ODR/BW table, bits 5:4): 00 = 20, 01 = 25,
// 10 = 50, 11 = 100 Hz.
inline constexpr uint8_t BW_380HZ_100HZ = 0b0011'0000;
inline constexpr uint8_t PD = 1u << 3;  // 0 = power-down, 1 = normal
inline constexpr uint8_t ZEN = 1u << 2;
inline constexpr uint8_t XEN = 1u << 1;
inline constexpr uint8_t YEN = 1u << 0;
}  // namespace ctrl1_g

// CTRL_REG4_G.
namespace ctrl4_g {
inline constexpr uint8_t BDU = 1u << 7;  // outputs not updated between reading LSB and MSB
inline constexpr uint8_t BLE = 1u << 6;  // 0 = little endian (LSB at the lower address)
inline constexpr uint8_t FS_MASK = 0b0011'0000;  // full scale: 00 = 245 dps (written as 0)
inline constexpr uint8_t ST_MASK = 0b0000'0110;  // self-test: 00 = normal mode
}  // namespace ctrl4_g

// CTRL_REG5_G.
namespace ctrl5_g {
inline constexpr uint8_t BOOT = 1u << 7;
inline constexpr uint8_t FIFO_EN = 1u << 6;
inline constexpr uint8_t HPEN = 1u << 4;
inline constexpr uint8_t OUT_SEL_MASK = 0b0000'0011;  // 00 = data after LPF1 only
}  // namespace ctrl5_g

// INT_CTRL_REG_M.
namespace int_ctrl_m {
inline constexpr uint8_t PP_OD = 1u << 4;  // 0 = push-pull INT pins
inline constexpr uint8_t IEA = 1u << 3;    // 1 = accel/mag interrupts active-high (rising DRDY)
inline constexpr uint8_t IEL = 1u << 2;    // 1 = latched; DRDY must pulse, not latch
}  // namespace int_ctrl_m

// CTRL_REG0_XM.
namespace ctrl0_xm {
inline constexpr uint8_t FIFO_EN = 1u << 6;
inline constexpr uint8_t WTM_EN = 1u << 5;
}  // namespace ctrl0_xm

// CTRL_REG1_XM.
namespace ctrl1_xm {
// Output data rate: 0000 = power-down, then 3.125 Hz doubling up to 1001 = 800, 1010 = 1600 Hz.
inline constexpr uint8_t AODR_MASK = 0b1111'0000;
inline constexpr uint8_t AODR_200HZ = 0b0111'0000;
inline constexpr uint8_t AODR_400HZ = 0b1000'0000;
inline constexpr uint8_t BDU = 1u << 3;
inline constexpr uint8_t AZEN = 1u << 2;
inline constexpr uint8_t AYEN = 1u << 1;
inline constexpr uint8_t AXEN = 1u << 0;
}  // namespace ctrl1_xm

// CTRL_REG2_XM.
namespace ctrl2_xm {
// Anti-alias filter bandwidth: 00 = 773, 01 = 194, 10 = 362, 11 = 50 Hz.
inline constexpr uint8_t ABW_MASK = 0b1100'0000;
inline constexpr uint8_t ABW_194HZ = 0b0100'0000;
inline constexpr uint8_t AFS_MASK = 0b0011'1000;  // full scale: 000 = ±2 g (written as 0)
inline constexpr uint8_t AST_MASK = 0b0000'0110;  // self-test: 00 = normal mode
}  // namespace ctrl2_xm

// CTRL_REG3_XM: what drives the INT1_XM pin.
namespace ctrl3_xm {
inline constexpr uint8_t P1_DRDYA = 1u << 2;  // accelerometer data-ready on INT1_XM
}  // namespace ctrl3_xm

// CTRL_REG7_XM.
namespace ctrl7_xm {
inline constexpr uint8_t AFDS = 1u << 5;  // 0 = accelerometer internal high-pass filter bypassed
}  // namespace ctrl7_xm

// Output data rates the driver decodes from the registers (the fake chip uses them as its clock).
constexpr double gyro_odr_hz(uint8_t ctrl_reg1_g) noexcept {
  constexpr double kRates[4] = {95.0, 190.0, 380.0, 760.0};  // DR = 00, 01, 10, 11
  if ((ctrl_reg1_g & ctrl1_g::PD) == 0) return 0.0;
  return kRates[(ctrl_reg1_g & ctrl1_g::DR_MASK) >> 6];
}

constexpr double accel_odr_hz(uint8_t ctrl_reg1_xm) noexcept {
  constexpr double kRates[16] = {0.0,   3.125, 6.25,   12.5, 25.0, 50.0, 100.0, 200.0,
                                 400.0, 800.0, 1600.0, 0.0,  0.0,  0.0,  0.0,   0.0};
  return kRates[(ctrl_reg1_xm & ctrl1_xm::AODR_MASK) >> 4];
}

// Mechanical characteristics table: typical sensitivities at the full scales we configure.
inline constexpr double kAccelSensitivity2g_mg_per_lsb = 0.061;
inline constexpr double kGyroSensitivity245dps_mdps_per_lsb = 8.75;

}  // namespace cubed::lsm9ds0
