#include "topics.hpp"

#include <cstdio>
#include <string>
#include <utility>

#include "controller_view.hpp"
#include "counters.hpp"
#include "logfmt/raw_log.hpp"
#include "snapshot.hpp"

namespace cubed::topics {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

json typed(const char* type, const char* description) { return {{"type", type}, {"description", description}}; }
json number(const char* d) { return typed("number", d); }
json integer(const char* d) { return typed("integer", d); }
json boolean(const char* d) { return typed("boolean", d); }
json text(const char* d) { return typed("string", d); }
// A claim about the motor now: null while its writer is not live (not its last words).
json claim(const char* type, const char* d) { return {{"type", json::array({type, "null"})}, {"description", d}}; }
json object(const char* description, json properties) {
  json required = json::array();
  for (const auto& [key, value] : properties.items()) required.push_back(key);
  return {{"type", "object"}, {"description", description}, {"properties", std::move(properties)},
          {"required", std::move(required)}};
}

// State::status bits as booleans: a plot shows them as 0/1 steps.
struct StatusBit {
  const char* name;
  uint32_t bit;
  const char* description;
};
constexpr StatusBit kStatusBits[] = {
    {"valid", shm::kValid, "all outputs trustworthy: a controller may act on them"},
    {"sensor1_ok", shm::kSensor1Ok, "sensor 1 delivered a good sample"},
    {"sensor2_ok", shm::kSensor2Ok, "sensor 2 delivered a good sample"},
    {"stale", shm::kStale, "a die returned no new data this cycle"},
    {"overrun", shm::kOverrun, "a die overwrote an unread sample"},
    {"saturated", shm::kSaturated, "a raw value sat at the end of its range"},
    {"implausible", shm::kImplausible, "the plausibility check failed"},
    {"bus_error", shm::kBusError, "the I2C burst failed"},
    {"reconfigured", shm::kReconfigured, "a register mismatch was rewritten"},
    {"edge_missed", shm::kEdgeMissed, "no data-ready edge: the sensors were polled"},
    {"warming_up", shm::kWarmingUp, "the filters have not converged yet"},
    {"deadline_missed", shm::kDeadlineMissed, "published after the configured deadline"},
    {"drive_fresh", shm::kDriveFresh, "the motor driver's report was fresh"},
    {"brake_holding", shm::kBrakeHolding, "the driver reported the wheel brake engaged"},
};

// The raw registers' names: the raw-log CSV's columns after t_ns, in the ring's order (ax ay az
// gx gy gz per sensor).
std::string raw_name(int sensor, int axis) { return std::string(logfmt::kRawColumns[1 + 6 * sensor + axis]); }

json state_schema() {
  json p = {
      {"sample_seq", integer("1, 2, 3, ... one per published sample")},
      {"edge_time_ns", integer("the sample's data-ready edge, CLOCK_MONOTONIC ns (the message's timestamp)")},
      {"publish_time_ns", integer("when cubed published it, CLOCK_MONOTONIC ns")},
      {"edge_to_publish_s", number("edge to published, s")},
      {"phi_rad", number("tilt about the pivot, rad (0 = upright)")},
      {"phi_deg", number("tilt about the pivot, degrees")},
      {"phi_dot_rad_s", number("tilt rate, rad/s")},
      {"phi_ddot_rad_s2", number("tilt acceleration, rad/s^2")},
      {"theta_rad", number("tilt towards the sensor z axis, rad")},
      {"wheel_speed_rad_s", number("wheel speed relative to the body, rad/s")},
      {"motor_torque_nm", number("motor torque over the interval ending at this edge, N m")},
      {"status", integer("State status bits")},
      {"missed_edges", integer("data-ready edges missed since cubed started")},
  };
  for (const StatusBit& b : kStatusBits) p[b.name] = boolean(b.description);
  json raw = json::object();
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < 6; ++a) raw[raw_name(k, a)] = integer("raw register value (LSB), as the sensor reported it");
  p["raw"] = object("the cycle's raw registers: s1/s2 = sensor 1/2, a = accelerometer, g = gyro (as cube-replay reads them)",
                    std::move(raw));
  return object("one estimator sample of cubed", std::move(p));
}

json summary_schema(const char* description) {
  return object(description, {{"count", integer("samples in the window")},
                              {"min_ns", integer("minimum, ns")},
                              {"mean_ns", integer("mean, ns")},
                              {"max_ns", integer("maximum, ns")},
                              {"p50_ns", integer("median, ns")},
                              {"p99_ns", integer("99th percentile, ns")},
                              {"p999_ns", integer("99.9th percentile, ns")}});
}

constexpr const char* kMetricDescriptions[shm::kMetricCount] = {
    "edge to previous edge", "|period - nominal period|", "edge to the loop running (wake-up)",
    "the I2C burst", "wake-up to published", "edge to published"};

json jitter_schema() {
  json p = {{"window_start_ns", integer("start of the 1 s window, CLOCK_MONOTONIC ns")}};
  for (uint32_t m = 0; m < shm::kMetricCount; ++m) p[shm::kMetricNames[m]] = summary_schema(kMetricDescriptions[m]);
  return object("the loop's latency summaries over the last complete second", std::move(p));
}

constexpr const char* kWriterDescription =
    "the writer as the bridge sees it: live, late (nothing new, its process alive), gone (exited or killed), "
    "stopped (shut down) or none; only a live writer's values are shown";

json controller_schema() {
  return object(
      "the controller beside cubed (cube-balancer): its status, its motor command, the driver's report",
      {{"present", boolean("a controller's status channel has a status")},
       {"live", boolean("the controller writes its status now: only then are mode and motor_enabled current")},
       {"writer", text(kWriterDescription)},
       {"writer_pid", integer("the controller's process id (0: none)")},
       {"mode", text("the controller's mode, e.g. balance; none, late, gone or stopped when it is not live")},
       {"reason", text("why the motor is off, or none; when not live, what its last status said")},
       {"stopped", boolean("the controller shut down")},
       {"age_ns", integer("age of the status, ns")},
       {"torque_nm", claim("number", "torque commanded this cycle, N m (null unless live)")},
       {"motor_enabled", claim("boolean", "the output has the motor on (null unless live)")},
       {"brake", claim("boolean", "the brake is commanded on (null unless live)")},
       {"holding", claim("boolean", "no new sample: the last command is held (null unless live)")},
       {"sample_seq", integer("the newest state sample the controller has")},
       {"late_samples", integer("samples late while cubed lived")},
       {"held_cycles", integer("cycles that held the last command")},
       {"writer_lost", integer("times cubed was found stopped or gone")},
       {"rejected_ridden", integer("invalid samples ridden through")},
       {"faults", integer("entries into the fault mode")},
       {"longest_gap_ns", integer("longest gap between two samples' publish times, ns")},
       {"command", object("the motor command channel",
                          {{"present", boolean("a controller has written commands")},
                           {"live", boolean("its writer writes commands now")},
                           {"writer", text(kWriterDescription)},
                           {"seq", integer("command number")},
                           {"torque_nm", claim("number", "commanded torque, N m (null unless live)")},
                           {"enable", claim("boolean", "the driver may apply the torque (null unless live)")},
                           {"brake", claim("boolean", "engage the wheel brake (null unless live)")}})},
       {"motor", object("the motor driver's report",
                        {{"present", boolean("a driver has reported")},
                         {"live", boolean("the driver reports now")},
                         {"writer", text(kWriterDescription)},
                         {"seq", integer("report number")},
                         {"wheel_speed_rad_s", claim("number", "wheel speed relative to the body, rad/s (null unless live)")},
                         {"applied_torque_nm", claim("number", "torque the driver applies now, N m (null unless live)")},
                         {"enabled", claim("boolean", "the output stage is on (null unless live)")},
                         {"brake", claim("boolean", "the brake is on (null unless live)")},
                         {"watchdog", text("ok, or why the driver turned itself off; the writer's state unless live")}})}});
}

json status_schema() {
  json counters = json::object();
  for (const cubestat::CounterName& c : cubestat::kCounterNames) counters[c.name] = integer("count since cubed started");
  return object("cubed's fault counters since start, its liveness, and the bridge's own counters, 1 Hz",
                {{"liveness", text("starting, running, stale, busy or stopped")},
                 {"writer", text("cubed as the bridge sees it, by the channels' rule: live, late (its process "
                                 "alive), gone (exited or killed), stopped or none (no sample yet)")},
                 {"age_s", number("age of the newest sample, s")},
                 {"rt_degraded", boolean("cubed runs without real-time priority or locked memory")},
                 {"simulated", boolean("the sensors are the simulated cube's")},
                 {"counters", object("cubed's counters since start", std::move(counters))},
                 {"bridge", object("the reader's own counters: cube-bridge's, or in a recording cubestat's (no clients)",
                                   {{"clients", integer("connected clients")},
                                    {"samples_read", integer("ring samples read")},
                                    {"ring_lost", integer("samples overwritten before the bridge read them")},
                                    {"messages_dropped", integer("messages dropped from slow clients' queues")},
                                    {"requests_refused", integer("client requests refused (answered with an error)")},
                                    {"clients_disconnected", integer("clients closed for exceeding a bound")},
                                    {"clients_refused", integer("connections turned away: too many clients")},
                                    {"segment_reopens", integer("a restarted cubed's segment mapped")}})}});
}

const char* watchdog_text(uint32_t w) {
  switch (static_cast<shm::DriverWatchdog>(w)) {
    case shm::DriverWatchdog::ok: return "ok";
    case shm::DriverWatchdog::absent: return "absent";
    case shm::DriverWatchdog::stale: return "stale";
    case shm::DriverWatchdog::busy: return "busy";
    case shm::DriverWatchdog::never: return "never";
  }
  return "unknown";
}

// "spin-up, motor on, torque 0.060 N m" / "idle (stopped), motor off".
std::string last_status_text(const shm::ControllerStatus& s) {
  char torque[32];
  std::snprintf(torque, sizeof torque, "%.3f", s.torque_nm);
  const std::string reason = cubestat::text_of(s.reason_text);
  return cubestat::text_of(s.mode_text) +
         (reason.empty() || reason == "none" ? "" : " (" + reason + ")") +
         ((s.flags & shm::kControllerMotorEnabled) != 0 ? ", motor on, torque " + std::string(torque) + " N m"
                                                        : ", motor off");
}

// A channel in a payload: whether it has a message, its writer (live or not, its word), then `fields`.
template <class T>
ordered_json channel_json(const ChannelView<T>& v, const ordered_json& fields) {
  ordered_json j = {{"present", v.last.has_value()}, {"live", v.live()}, {"writer", shm::to_string(v.writer)}};
  j.update(fields);
  return j;
}

std::string seconds_text(int64_t ns) {
  char t[32];
  std::snprintf(t, sizeof t, "%.1f s", static_cast<double>(ns) * 1e-9);
  return t;
}

}  // namespace

json channel_schema(ChannelId id) {
  switch (id) {
    case kStateChannel: return state_schema();
    case kJitterChannel: return jitter_schema();
    case kControllerChannel: return controller_schema();
    case kStatusChannel: return status_schema();
  }
  return {};
}

const std::vector<ChannelInfo>& channel_infos() {
  static const std::vector<ChannelInfo> infos = {
      {kStateChannel, "/cube/state", "cube.State", state_schema().dump()},
      {kJitterChannel, "/cube/jitter", "cube.Jitter", jitter_schema().dump()},
      {kControllerChannel, "/cube/controller", "cube.Controller", controller_schema().dump()},
      {kStatusChannel, "/cube/status", "cube.Status", status_schema().dump()},
  };
  return infos;
}

ordered_json state_payload(const shm::RingSample& s, uint32_t missed_edges) {
  constexpr double kDegPerRad = 57.29577951308232;
  ordered_json j;
  j["sample_seq"] = s.state.sample_seq;
  j["edge_time_ns"] = s.state.edge_time_ns;
  j["publish_time_ns"] = s.state.publish_time_ns;
  j["edge_to_publish_s"] = static_cast<double>(s.state.publish_time_ns - s.state.edge_time_ns) * 1e-9;
  j["phi_rad"] = s.state.phi;
  j["phi_deg"] = s.state.phi * kDegPerRad;
  j["phi_dot_rad_s"] = s.state.phi_dot;
  j["phi_ddot_rad_s2"] = s.state.phi_ddot;
  j["theta_rad"] = s.state.theta;
  j["wheel_speed_rad_s"] = s.state.wheel_speed_rad_s;
  j["motor_torque_nm"] = s.state.motor_torque_nm;
  j["status"] = s.state.status;
  j["missed_edges"] = missed_edges;
  for (const StatusBit& b : kStatusBits) j[b.name] = (s.state.status & b.bit) != 0;
  ordered_json raw;
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < 6; ++a) raw[raw_name(k, a)] = s.raw[k][a];
  j["raw"] = std::move(raw);
  return j;
}

ordered_json jitter_payload(const shm::Stats& stats) {
  ordered_json j;
  j["window_start_ns"] = stats.window_start_ns;
  for (uint32_t m = 0; m < shm::kMetricCount; ++m) {
    const shm::LatencySummary& s = stats.last_second[m];
    j[shm::kMetricNames[m]] = {{"count", s.count}, {"min_ns", s.min_ns}, {"mean_ns", s.mean_ns},
                               {"max_ns", s.max_ns}, {"p50_ns", s.p50_ns}, {"p99_ns", s.p99_ns},
                               {"p999_ns", s.p999_ns}};
  }
  return j;
}

ordered_json controller_payload(const ControllerInputs& in) {
  const ChannelView<shm::ControllerStatus>& st = in.status;
  const cubestat::ControllerView v = cubestat::controller_view(st, in.now_ns);
  ordered_json j = {{"present", st.last.has_value()}};
  j.update(cubestat::controller_json(v, shm::to_string(st.writer)));
  if (!st.live()) {  // one text for a panel: what the writer is, and what its last status said
    const std::string pid = "controller pid " + std::to_string(st.pid);
    std::string reason = "no controller";
    switch (st.writer) {
      case WriterView::late: reason = pid + " writes nothing, its process alive (hung or stopped by a signal)"; break;
      case WriterView::gone: reason = pid + " exited or was killed"; break;
      case WriterView::stopped: reason = pid + " shut down"; break;
      case WriterView::none:
      case WriterView::live: break;
    }
    if (st.last) reason += "; its last status (" + seconds_text(v.age_ns) + " old): " + last_status_text(v.status);
    j["mode"] = st.writer == WriterView::live ? "none" : shm::to_string(st.writer);
    j["reason"] = reason;
  }
  // A claim about the motor now: the value while its writer is live, else null (unknown).
  const auto now = [](bool is_live, auto value) { return is_live ? ordered_json(value) : ordered_json(); };
  const shm::MotorCommand c = in.command.last.value_or(shm::MotorCommand{});
  const bool command_live = in.command.live();
  j["command"] = channel_json(in.command, {{"seq", c.seq},
                                           {"torque_nm", now(command_live, c.torque_nm)},
                                           {"enable", now(command_live, (c.flags & shm::kMotorEnable) != 0)},
                                           {"brake", now(command_live, (c.flags & shm::kBrakeOn) != 0)}});
  const shm::MotorReport r = in.report.last.value_or(shm::MotorReport{});
  const bool report_live = in.report.live();
  j["motor"] = channel_json(
      in.report, {{"seq", r.seq},
                  {"wheel_speed_rad_s", now(report_live, r.wheel_speed_rad_s)},
                  {"applied_torque_nm", now(report_live, r.applied_torque_nm)},
                  {"enabled", now(report_live, (r.flags & shm::kReportMotorEnabled) != 0)},
                  {"brake", now(report_live, (r.flags & shm::kReportBrakeOn) != 0)},
                  {"watchdog", report_live                            ? watchdog_text(r.watchdog)
                               : in.report.writer == WriterView::none ? "absent"
                                                                      : shm::to_string(in.report.writer)}});
  return j;
}

ordered_json status_payload(const shm::Stats& stats, const shm::LivenessReport& live, WriterView writer,
                            uint64_t writer_flags, const BridgeCounters& bridge) {
  ordered_json counters;
  for (const cubestat::CounterName& c : cubestat::kCounterNames) counters[c.name] = stats.counters.*c.field;
  ordered_json j;
  j["liveness"] = cubestat::liveness_name(live.liveness);
  j["writer"] = shm::to_string(writer);
  j["age_s"] = live.age_ns < 0 ? 0.0 : static_cast<double>(live.age_ns) * 1e-9;
  j["rt_degraded"] = (writer_flags & shm::kRtDegraded) != 0;
  j["simulated"] = (writer_flags & shm::kSimulated) != 0;
  j["counters"] = std::move(counters);
  j["bridge"] = {{"clients", bridge.clients},
                 {"samples_read", bridge.samples_read},
                 {"ring_lost", bridge.ring_lost},
                 {"messages_dropped", bridge.messages_dropped},
                 {"requests_refused", bridge.requests_refused},
                 {"clients_disconnected", bridge.clients_disconnected},
                 {"clients_refused", bridge.clients_refused},
                 {"segment_reopens", bridge.segment_reopens}};
  return j;
}

}  // namespace cubed::topics
