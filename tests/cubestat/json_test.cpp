// --once --json prints exactly one object with the documented keys and the segment's values.
#include <cstring>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cubed/shm/channel.hpp>
#include <cubed/shm/clock.hpp>
#include <cubed/shm/controller_status.hpp>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

TEST(CubestatJson, OnceJsonIsExactlyOneObjectWithTheSegmentsValues) {
  const FixedSegment seg("json");
  const Output o = run({"--shm", seg.name, "--once", "--json"});
  ASSERT_EQ(o.exit_status, 0) << o.err;
  ASSERT_FALSE(o.out.empty());
  EXPECT_EQ(o.out.find('\n'), o.out.size() - 1) << "exactly one line: " << o.out;
  const auto j = nlohmann::json::parse(o.out);
  ASSERT_TRUE(j.is_object());

  const int64_t last_edge = seg.first_edge_ns + 399 * kGrid;
  EXPECT_EQ(j.at("seq"), 400);
  EXPECT_DOUBLE_EQ(j.at("rate_hz").get<double>(), 200.0);  // exact 5 ms edge grid in the ring
  EXPECT_DOUBLE_EQ(j.at("phi_rad").get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j.at("phi_dot_rad_s").get<double>(), -0.2);
  EXPECT_DOUBLE_EQ(j.at("phi_ddot_rad_s2").get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j.at("theta_rad").get<double>(), 0.01);
  EXPECT_EQ(j.at("status"), 7);
  EXPECT_EQ(j.at("status_letters"), "V12...........");
  EXPECT_EQ(j.at("stale"), false);
  EXPECT_EQ(j.at("healthy"), true);
  EXPECT_EQ(j.at("verdict"), "ok");
  EXPECT_EQ(j.at("edge_time_ns"), last_edge);
  EXPECT_EQ(j.at("publish_time_ns"), last_edge + 200'000);
  EXPECT_GE(j.at("age_ns").get<int64_t>(), 0);
  EXPECT_EQ(j.at("writer").at("state"), "running");
  EXPECT_EQ(j.at("writer").at("period_ns"), kHour);
  EXPECT_EQ(j.at("writer").at("flags"), nlohmann::json::array({"simulated"}));

  const auto& w = j.at("rate_window");
  EXPECT_EQ(w.at("periods"), 200);  // 1 s window on a 5 ms grid
  EXPECT_DOUBLE_EQ(w.at("period_mean_ns").get<double>(), 5e6);
  EXPECT_DOUBLE_EQ(w.at("period_min_ns").get<double>(), 5e6);
  EXPECT_DOUBLE_EQ(w.at("period_max_ns").get<double>(), 5e6);
  EXPECT_DOUBLE_EQ(w.at("period_stddev_ns").get<double>(), 0.0);

  // Every metric, both windows, every figure in ns: fixed_summary(m, w).
  const char* metrics[] = {"period", "period_error", "wakeup", "bus", "processing", "total"};
  for (int m = 0; m < 6; ++m)
    for (int win = 0; win < 2; ++win) {
      const auto& s = j.at("latency").at(metrics[m]).at(win == 0 ? "since_start" : "last_second");
      const shm::LatencySummary e = fixed_summary(m, win);
      EXPECT_EQ(s.at("min_ns"), e.min_ns) << metrics[m];
      EXPECT_EQ(s.at("max_ns"), e.max_ns) << metrics[m];
      EXPECT_EQ(s.at("mean_ns"), e.mean_ns) << metrics[m];
      EXPECT_EQ(s.at("p50_ns"), e.p50_ns) << metrics[m];
      EXPECT_EQ(s.at("p99_ns"), e.p99_ns) << metrics[m];
      EXPECT_EQ(s.at("p999_ns"), e.p999_ns) << metrics[m];
      EXPECT_EQ(s.at("count"), e.count) << metrics[m];
    }

  // Every counter by name, in layout order: counter k = 11 * (k + 1).
  const char* counters[] = {"cycles", "missed_edges", "edge_timeouts", "overruns", "deadline_misses", "over_period",
                            "bus_errors", "nacks", "whoami_errors", "register_mismatches", "reconfigurations",
                            "stale_samples", "overrun_samples", "saturated_samples", "implausible_samples",
                            "invalid_published", "log_dropped", "bus_transfers"};
  ASSERT_EQ(j.at("counters").size(), 18U);
  for (int k = 0; k < 18; ++k) EXPECT_EQ(j.at("counters").at(counters[k]), 11 * (k + 1)) << counters[k];
  EXPECT_EQ(j.at("deadline_ns"), 1'500'000);
  // The bus as the writer found it at start-up.
  const auto& bus = j.at("bus");
  EXPECT_EQ(bus.at("device"), "/dev/i2c-1");
  EXPECT_EQ(bus.at("adapter"), "bcm2835 (i2c@7e804000)");
  EXPECT_EQ(bus.at("transfer_plan"), "per_transaction");
  EXPECT_EQ(bus.at("transfers_per_cycle"), 4);
  EXPECT_EQ(bus.at("plan_trial"), "combined refused: errno 95");
}

// A controller beside the state publishes its status on "<state>.controller": --json carries
// it, --once prints it under the row; without one, "controller" is null.
TEST(CubestatJson, TheControllersStatusIsShownWhenOnePublishes) {
  const FixedSegment seg("json_ctrl");
  {
    const Output o = run({"--shm", seg.name, "--once", "--json"});
    ASSERT_EQ(o.exit_status, 0) << o.err;
    EXPECT_TRUE(nlohmann::json::parse(o.out).at("controller").is_null()) << o.out;
  }
  // Written once on a channel of a long period: current for the whole test.
  auto channel = shm::ChannelWriter<shm::ControllerStatus>::create(seg.name + ".controller", kHour);
  shm::ControllerStatus st{};
  st.seq = 7;
  st.time_ns = shm::monotonic_ns();
  st.sample_seq = 400;
  st.torque_nm = 0.125;
  st.flags = shm::kControllerMotorEnabled | shm::kControllerHolding;
  shm::set_text(st.mode_text, "balance");
  shm::set_text(st.reason_text, "none");
  st.late_samples = 3;
  st.held_cycles = 4;
  st.writer_lost = 1;
  st.rejected_ridden = 2;
  st.faults = 5;
  st.longest_gap_ns = 14'500'000;
  channel.publish(st);

  const Output o = run({"--shm", seg.name, "--once", "--json"});
  ASSERT_EQ(o.exit_status, 0) << o.err;
  const auto c = nlohmann::json::parse(o.out).at("controller");
  ASSERT_TRUE(c.is_object()) << o.out;
  EXPECT_EQ(c.at("mode"), "balance");
  EXPECT_EQ(c.at("reason"), "none");
  EXPECT_EQ(c.at("stopped"), false);
  EXPECT_EQ(c.at("writer"), "running");
  EXPECT_EQ(c.at("writer_pid"), ::getpid());
  EXPECT_EQ(c.at("live"), true);
  EXPECT_DOUBLE_EQ(c.at("torque_nm").get<double>(), 0.125);
  EXPECT_EQ(c.at("motor_enabled"), true);
  EXPECT_EQ(c.at("brake"), false);
  EXPECT_EQ(c.at("holding"), true);
  EXPECT_EQ(c.at("sample_seq"), 400);
  EXPECT_EQ(c.at("late_samples"), 3);
  EXPECT_EQ(c.at("held_cycles"), 4);
  EXPECT_EQ(c.at("writer_lost"), 1);
  EXPECT_EQ(c.at("rejected_ridden"), 2);
  EXPECT_EQ(c.at("faults"), 5);
  EXPECT_EQ(c.at("longest_gap_ns"), 14'500'000);
  EXPECT_GE(c.at("age_ns").get<int64_t>(), 0);

  const Output once = run({"--shm", seg.name, "--once"});
  ASSERT_EQ(once.exit_status, 0) << once.err;
  EXPECT_NE(once.out.find("controller balance (none), torque 0.1250 N m, HOLDING; late 3 (held 4), writer lost 1, "
                          "ridden 2, faults 5, longest gap 14.5 ms"),
            std::string::npos)
      << once.out;
}

// The controller's text fields come from another process: one that fills them to the end, with
// no NUL, is shown up to its size, never with the bytes after it.
TEST(CubestatJson, ControllerTextWithoutANulIsCutAtItsSize) {
  const FixedSegment seg("json_ctrl_text");
  auto channel = shm::ChannelWriter<shm::ControllerStatus>::create(seg.name + ".controller", kHour);
  shm::ControllerStatus st{};
  st.seq = 1;
  st.time_ns = shm::monotonic_ns();
  std::memset(st.mode_text, 'm', sizeof st.mode_text);
  std::memset(st.reason_text, 'r', sizeof st.reason_text);
  st.late_samples = 0x4141414141414141ULL;  // "AAAAAAAA" right after the reason
  channel.publish(st);
  const Output o = run({"--shm", seg.name, "--once", "--json"});
  ASSERT_EQ(o.exit_status, 0) << o.err;
  const auto c = nlohmann::json::parse(o.out).at("controller");
  EXPECT_EQ(c.at("mode"), std::string(sizeof st.mode_text, 'm'));
  EXPECT_EQ(c.at("reason"), std::string(sizeof st.reason_text, 'r'));
  const Output text = run({"--shm", seg.name, "--once"});
  EXPECT_NE(text.out.find("controller " + std::string(16, 'm') + " (" + std::string(64, 'r') + "),"), std::string::npos)
      << text.out;
}

TEST(CubestatJson, HistJsonCarriesTheBins) {
  const FixedSegment seg("json_hist");
  const Output o = run({"--shm", seg.name, "--once", "--json", "--hist"});
  ASSERT_EQ(o.exit_status, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  const auto& wk = j.at("histograms").at("wakeup");
  EXPECT_EQ(wk.at("total"), 11);
  EXPECT_EQ(wk.at("underflow"), 1);
  EXPECT_EQ(wk.at("overflow"), 2);
  ASSERT_EQ(wk.at("bins").size(), 2U);
  EXPECT_EQ(wk.at("bins")[0], (nlohmann::json{{"lo_ns", 19456}, {"hi_ns", 20480}, {"count", 3}}));
  EXPECT_EQ(wk.at("bins")[1], (nlohmann::json{{"lo_ns", 38912}, {"hi_ns", 40960}, {"count", 5}}));
  const auto& pr = j.at("histograms").at("processing");
  ASSERT_EQ(pr.at("bins").size(), 1U);
  EXPECT_EQ(pr.at("bins")[0].at("count"), 4);
}

// Before the first sample the values are null, not a misleading 0.
TEST(CubestatJson, NoSampleYetGivesNulls) {
  const FixedSegment seg("json_empty", kHour, 0);
  const Output o = run({"--shm", seg.name, "--once", "--json"});
  EXPECT_EQ(o.exit_status, 1);
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_TRUE(j.at("seq").is_null());
  EXPECT_TRUE(j.at("phi_rad").is_null());
  EXPECT_TRUE(j.at("rate_hz").is_null());
  EXPECT_EQ(j.at("stale"), true);
  EXPECT_EQ(j.at("verdict"), "STARTING");
}

}  // namespace
}  // namespace cubed::cubestat::test
