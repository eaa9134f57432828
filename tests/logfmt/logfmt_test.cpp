// The log formats: exact headers, lossless round trips, extra columns tolerated, and errors
// that name the file, line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "logfmt/drive_columns.hpp"
#include "logfmt/format_error.hpp"
#include "logfmt/raw_log.hpp"
#include "logfmt/state_log.hpp"

namespace cubed::logfmt {
namespace {

std::string error_of(const std::string& text, bool raw) {
  std::istringstream in(text);
  try {
    if (raw) {
      RawLogReader r(in, "run.csv");
      RawRow row;
      while (r.next(row)) {
      }
    } else {
      StateLogReader r(in, "est.csv");
      StateRow row;
      while (r.next(row)) {
      }
    }
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

const std::string kRawHeader = "t_ns,s1_ax,s1_ay,s1_az,s1_gx,s1_gy,s1_gz,s2_ax,s2_ay,s2_az,s2_gx,s2_gy,s2_gz";

TEST(RawLog, HeaderIsExactlyTheTeamsFormat) {
  std::ostringstream out;
  RawLogWriter plain(out, false);
  EXPECT_EQ(out.str(), kRawHeader + "\n");
  std::ostringstream out2;
  RawLogWriter fresh(out2);
  EXPECT_EQ(out2.str(), kRawHeader + ",s1_a_fresh,s1_g_fresh,s2_a_fresh,s2_g_fresh\n");
}

TEST(RawLog, RoundTripsExtremesAndFreshFlags) {
  for (bool with_fresh : {true, false}) {
    std::stringstream io;
    RawLogWriter w(io, with_fresh);
    RawRow a;
    a.t_ns = 9'000'000'000'000'000'000;  // far past 2³²
    a.accel = {{{-32768, 32767, 0}, {1, -1, 123}}};
    a.gyro = {{{55, -55, 32767}, {-32768, 7, 8}}};
    a.fresh = {{{true, false}, {false, true}}};
    RawRow b;
    b.t_ns = -5;  // CLOCK_MONOTONIC never is, but the format does not care
    w.write(a);
    w.write(b);
    RawLogReader r(io, "mem");
    RawRow got;
    ASSERT_TRUE(r.next(got));
    EXPECT_EQ(got.t_ns, a.t_ns);
    EXPECT_EQ(got.accel, a.accel);
    EXPECT_EQ(got.gyro, a.gyro);
    EXPECT_EQ(got.has_fresh, with_fresh);
    if (with_fresh) {
      EXPECT_EQ(got.fresh, a.fresh);
    }
    ASSERT_TRUE(r.next(got));
    EXPECT_EQ(got.t_ns, -5);
    EXPECT_FALSE(r.next(got));
  }
}

TEST(RawLog, ToleratesExtraColumnsAndCrLf) {
  std::istringstream in(kRawHeader + ",note,x\r\n1,2,3,4,5,6,7,8,9,10,11,12,13,hello,\r\n\r\n");
  RawLogReader r(in, "win.csv");
  RawRow row;
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.t_ns, 1);
  EXPECT_EQ(row.gyro[1][2], 13);
  EXPECT_FALSE(row.has_fresh);
  EXPECT_FALSE(r.next(row));
}

TEST(RawLog, WrongHeaderNamesFileAndColumn) {
  const std::string msg = error_of("t_ns,s1_ax,s1_ay,s1_az,s1_gz,s1_gy,s1_gx\n", true);
  EXPECT_NE(msg.find("run.csv:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("column 5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("s1_gx"), std::string::npos) << msg;
  EXPECT_NE(error_of("", true).find("run.csv: empty file"), std::string::npos);
}

TEST(RawLog, MalformedRowNamesFileLineAndColumn) {
  const std::string good = "1,2,3,4,5,6,7,8,9,10,11,12,13\n";
  std::string msg = error_of(kRawHeader + "\n" + good + "2,2,3,x4,5,6,7,8,9,10,11,12,13\n", true);
  EXPECT_NE(msg.find("run.csv:3: column 4 (s1_az)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'x4'"), std::string::npos) << msg;
  msg = error_of(kRawHeader + "\n" + "1,2,3,40000,5,6,7,8,9,10,11,12,13\n", true);
  EXPECT_NE(msg.find("run.csv:2: column 4 (s1_az): expected an integer in [-32768, 32767]"), std::string::npos) << msg;
  msg = error_of(kRawHeader + "\n" + "1,2,3\n", true);
  EXPECT_NE(msg.find("run.csv:2: expected at least 13 fields"), std::string::npos) << msg;
  msg = error_of(kRawHeader + ",s1_a_fresh,s1_g_fresh,s2_a_fresh,s2_g_fresh\n" + "1,2,3,4,5,6,7,8,9,10,11,12,13,1,0,2,1\n", true);
  EXPECT_NE(msg.find("run.csv:2: column 16 (s2_a_fresh): expected an integer in [0, 1]"), std::string::npos) << msg;
}

TEST(StateLog, HeaderAndLosslessRoundTrip) {
  std::stringstream io;
  static constexpr std::string_view kExtra[] = {"wheel_speed"};
  StateLogWriter w(io, kExtra);
  EXPECT_EQ(io.str(), "t_ns,phi,phi_dot,phi_ddot,theta,wheel_speed\n");
  const StateRow a{{10'000'000'000, 0.1 + 0.2, -1.0 / 3.0, 6.02214076e23}, std::numeric_limits<double>::denorm_min()};
  const double extra[] = {-123.456};
  w.write(a, extra);
  StateLogReader r(io, "truth.csv");
  StateRow got;
  ASSERT_TRUE(r.next(got));
  EXPECT_EQ(got.t_ns, a.t_ns);
  EXPECT_EQ(got.phi, a.phi);  // bit-exact: the writer uses the shortest round-trip form
  EXPECT_EQ(got.phi_dot, a.phi_dot);
  EXPECT_EQ(got.phi_ddot, a.phi_ddot);
  EXPECT_EQ(got.theta, a.theta);
  EXPECT_EQ(r.extra("wheel_speed"), -123.456);
  EXPECT_THROW(r.extra("nope"), FormatError);
  EXPECT_FALSE(r.next(got));
}

TEST(StateLog, EstimateWithoutExtrasReadsAndBadRowsAreNamed) {
  std::istringstream in("t_ns,phi,phi_dot,phi_ddot,theta\n5,0.1,0.2,0.3,0.04\n");
  StateLogReader r(in, "est.csv");
  StateRow row;
  ASSERT_TRUE(r.next(row));
  EXPECT_EQ(row.phi_ddot, 0.3);
  std::string msg = error_of("t_ns,phi,phi_dot,phi_ddot,theta\n5,0.1,0.2,0.3,0.04\n6,0.1,nan,0.3,0.04\n", false);
  EXPECT_NE(msg.find("est.csv:3: column 3 (phi_dot): expected a finite decimal number, got 'nan'"), std::string::npos) << msg;
  msg = error_of("t_ns,phi,phi_dot,theta,phi_ddot\n", false);
  EXPECT_NE(msg.find("est.csv:1: column 4: expected header 'phi_ddot', got 'theta'"), std::string::npos) << msg;
  msg = error_of("t_ns,phi,phi_dot,phi_ddot,theta\n1.5,0,0,0,0\n", false);
  EXPECT_NE(msg.find("est.csv:2: column 1 (t_ns): expected an integer"), std::string::npos) << msg;
}


// The motor driver's columns (drive_columns.hpp) as cubestat --record appends them to a raw
// row and cube-sim to its truth log: read back exactly, optional ones defaulted, bad ones named.
TEST(DriveColumns, RoundTripInARawLogAndDefaultsInAnOlderTruthLog) {
  const DriveRow d{-213.25, 0.1 + 0.2, true, false};
  std::stringstream raw;
  raw << kRawHeader << ",phi,wheel_speed,motor_torque_nm,brake,drive_fresh\n"
      << "7,1,2,3,4,5,6,7,8,9,10,11,12,0.5" << format_drive(d) << "\n";
  RawLogReader r(raw, "rec.csv");
  RawRow row;
  ASSERT_TRUE(r.next(row));
  ASSERT_TRUE(row.drive.has_value());
  EXPECT_EQ(row.drive->wheel_speed_rad_s, d.wheel_speed_rad_s);
  EXPECT_EQ(row.drive->motor_torque_nm, d.motor_torque_nm);  // bit-exact
  EXPECT_TRUE(row.drive->brake);
  EXPECT_FALSE(row.drive->fresh);
  EXPECT_EQ(r.extra("phi"), 0.5);
  EXPECT_TRUE(r.has_column("drive_fresh"));
  EXPECT_FALSE(r.has_column("theta"));
  EXPECT_THROW((void)r.extra("theta"), FormatError);

  std::istringstream truth("t_ns,phi,phi_dot,phi_ddot,theta,wheel_speed,motor_torque_nm\n5,0,0,0,0,12.5,-0.04\n");
  StateLogReader t(truth, "truth.csv");
  StateRow s;
  ASSERT_TRUE(t.next(s));
  const std::optional<DriveRow> td = t.drive();
  ASSERT_TRUE(td.has_value());
  EXPECT_EQ(td->wheel_speed_rad_s, 12.5);
  EXPECT_EQ(td->motor_torque_nm, -0.04);
  EXPECT_FALSE(td->brake);  // no brake column: released
  EXPECT_TRUE(td->fresh);   // no drive_fresh column: every row fresh

  std::istringstream none("t_ns,phi,phi_dot,phi_ddot,theta,wheel_speed\n5,0,0,0,0,12.5\n");
  StateLogReader n(none, "est.csv");
  ASSERT_TRUE(n.next(s));
  EXPECT_FALSE(n.drive().has_value());  // a wheel speed alone is not a drive

  std::istringstream bad("t_ns,phi,phi_dot,phi_ddot,theta,wheel_speed,motor_torque_nm,brake\n5,0,0,0,0,1,0,2\n");
  StateLogReader b(bad, "bad.csv");
  ASSERT_TRUE(b.next(s));
  try {
    (void)b.drive();
    ADD_FAILURE() << "brake = 2 accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2: column 8 (brake): expected an integer in [0, 1]"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cubed::logfmt
