#include "balancer_config.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include <fmt/core.h>
#include <toml++/toml.h>

#include <cubed/shm/names.hpp>

#include "config/config.hpp"
#include "config/config_error.hpp"
#include "config/config_file.hpp"
#include "config/config_layers.hpp"
#include "config/shm_names.hpp"
#include "config/table_reader.hpp"

namespace cubed::balancer {
namespace {

using config::NumberRange;
using config::TableReader;

bool shm_name(const std::string& n) { return shm::valid_name(n); }
bool shm_name_or_empty(const std::string& n) { return n.empty() || shm_name(n); }
bool absolute_path(const std::string& p) { return !p.empty() && p.front() == '/'; }
bool non_empty(const std::string& s) { return !s.empty(); }


void read_channels(TableReader& root, ChannelNames& c) {
  TableReader t = root.table("channels");
  t.string("state", c.state, shm_name, "a POSIX shm name: " + shm::name_rule());
  t.string("command", c.command, shm_name_or_empty, "\"\" (state + \".command\") or a POSIX shm name");
  t.string("motor", c.motor, shm_name_or_empty, "\"\" (state + \".motor\") or a POSIX shm name");
  t.string("controller", c.controller, shm_name_or_empty, "\"\" (state + \".controller\") or a POSIX shm name");
  t.finish();
}

void read_gains(TableReader& root, Gains& g) {
  TableReader t = root.table("gains");
  t.number("k_phi", g.k_phi, {-1000, 1000}, "N m/rad");
  t.number("k_phi_dot", g.k_phi_dot, {-100, 100}, "N m s/rad");
  t.number("k_wheel", g.k_wheel, {-1, 1}, "N m s/rad");
  t.finish();
}

void read_limits(TableReader& root, Limits& l) {
  TableReader t = root.table("limits");
  t.number("max_torque_nm", l.max_torque_nm, {0, 5, true}, "N m");
  t.number("max_wheel_speed_rad_s", l.max_wheel_speed_rad_s, {0, 1000, true}, "rad/s");
  t.number("max_balance_phi_deg", l.max_balance_phi_deg, {0, 45, true}, "degrees");
  t.number("max_phi_dot_rad_s", l.max_phi_dot_rad_s, {0, 100, true}, "rad/s");
  t.integer("max_rejected_samples", l.max_rejected_samples, 0, 10, "number of samples");
  t.integer("max_late_periods", l.max_late_periods, 0, 20, "number of periods");
  t.finish();
}

void read_jump_up(TableReader& root, JumpUp& j, const Limits& l) {
  TableReader t = root.table("jump_up");
  t.number("floor_angle_deg", j.floor_angle_deg, {0, 90, true}, "degrees");
  t.number("face_tolerance_deg", j.face_tolerance_deg, {0, 20, true}, "degrees");
  t.number("wheel_speed_rad_s", j.wheel_speed_rad_s, {0, 1000, true}, "rad/s");
  t.number("spin_gain_nm_s", j.spin_gain_nm_s, {0, 1, true}, "N m s/rad");
  t.number("spin_torque_rate_nm_per_s", j.spin_torque_rate_nm_per_s, {0, 1000, true}, "N m/s");
  t.number("settle_s", j.settle_s, {0, 10}, "seconds");
  t.number("speed_tolerance", j.speed_tolerance, {0, 0.1, true}, "");
  t.number("catch_deg", j.catch_deg, {0, 30, true}, "degrees");
  t.number("brake_timeout_s", j.brake_timeout_s, {0, 10, true}, "seconds");
  if (j.wheel_speed_rad_s >= l.max_wheel_speed_rad_s)
    t.fail("wheel_speed_rad_s", std::to_string(j.wheel_speed_rad_s),
           "expected less than limits.max_wheel_speed_rad_s = " + std::to_string(l.max_wheel_speed_rad_s));
  if (j.catch_deg > l.max_balance_phi_deg)
    t.fail("catch_deg", std::to_string(j.catch_deg),
           "expected at most limits.max_balance_phi_deg = " + std::to_string(l.max_balance_phi_deg));
  t.finish();
}

void read_identify(TableReader& root, Identify& id, const Limits& l) {
  TableReader t = root.table("identify");
  t.number("step_nm", id.step_nm, {0, 1, true}, "N m");
  t.number("step_interval_s", id.step_interval_s, {0.01, 10}, "seconds");
  t.number("steps_s", id.steps_s, {0.01, 60}, "seconds");
  t.number("settle_s", id.settle_s, {0, 60}, "seconds");
  t.number("fall_deg", id.fall_deg, {0, 45, true, true}, "degrees");
  t.number("fall_max_s", id.fall_max_s, {0, 10, true}, "seconds");
  t.number("fall_start_phi_deg", id.fall_start_phi_deg, {0, 5, true}, "degrees");
  t.number("fall_start_phi_dot_rad_s", id.fall_start_phi_dot_rad_s, {0, 5, true}, "rad/s");
  t.number("duration_s", id.duration_s, {0, 86400}, "seconds");
  // Cross-key rules: the steps ride on the LQR command and must leave it room; a fall must
  // end (and the LQR catch it) before the tilt limit faults; a fall must start inside it.
  if (id.step_nm >= l.max_torque_nm)
    t.fail("step_nm", fmt::format("{:g}", id.step_nm),
           "expected less than limits.max_torque_nm = " + fmt::format("{:g}", l.max_torque_nm));
  if (id.steps_s < id.step_interval_s)
    t.fail("steps_s", fmt::format("{:g}", id.steps_s),
           "expected at least identify.step_interval_s = " + fmt::format("{:g}", id.step_interval_s));
  if (id.fall_deg >= l.max_balance_phi_deg)
    t.fail("fall_deg", fmt::format("{:g}", id.fall_deg),
           "expected less than limits.max_balance_phi_deg = " + fmt::format("{:g}", l.max_balance_phi_deg) +
               " (the fall must end before the tilt limit faults)");
  if (id.fall_start_phi_deg >= id.fall_deg)
    t.fail("fall_start_phi_deg", fmt::format("{:g}", id.fall_start_phi_deg),
           "expected less than identify.fall_deg = " + fmt::format("{:g}", id.fall_deg));
  t.finish();
}

constexpr const char* kBiasNames[] = {"as-is", "disabled", "pull-down", "pull-up"};

void read_bias(TableReader& t, std::string_view key, GpioBias& out) {
  t.choice(key, out,
           {{"pull-down", GpioBias::pull_down}, {"pull-up", GpioBias::pull_up}, {"disabled", GpioBias::disabled},
            {"as-is", GpioBias::as_is}});
}

// A pull decides the level of a line nothing drives (the firmware's input at boot, a pin made
// an input): it must pull towards `safe_active` (logical), or a released line acts.
bool pull_holds(GpioBias bias, bool active_low, bool safe_active) {
  if (bias != GpioBias::pull_down && bias != GpioBias::pull_up) return true;
  const bool pulled_active = (bias == GpioBias::pull_up) != active_low;
  return pulled_active == safe_active;
}
GpioBias pull_towards(bool active_low, bool safe_active) {
  return (safe_active != active_low) ? GpioBias::pull_up : GpioBias::pull_down;
}

void check_pull(TableReader& t, const std::string& bias_key, GpioBias bias, const std::string& active_low_key,
                bool active_low, bool safe_active, const std::string& safe_what) {
  if (pull_holds(bias, active_low, safe_active)) return;
  const bool pulled_high = bias == GpioBias::pull_up;
  const char* want = kBiasNames[static_cast<int>(pull_towards(active_low, safe_active))];
  t.fail(bias_key, fmt::format("\"{}\" with {} = {}", kBiasNames[static_cast<int>(bias)], active_low_key, active_low),
         fmt::format("expected \"{}\" (or \"disabled\"/\"as-is\" with an external resistor): with {} = {} a "
                     "released line pulled {} is {}, it must be {}",
                     want, active_low_key, active_low, pulled_high ? "high" : "low",
                     !safe_active ? "active" : "inactive", safe_what));
}

std::string shown(const std::string& s) { return "\"" + s + "\""; }
std::string shown(bool b) { return b ? "true" : "false"; }
std::string shown(GpioBias b) { return shown(std::string(kBiasNames[static_cast<int>(b)])); }

// The keys the motor-off needs (what --safe-off drives), declared once: the loader reads them
// strictly, --safe-off each on its own. each(default_text, read) runs one read and says whether
// it worked (the strict one throws instead). Returns whether the enable and the brake line's
// pulls were read.
struct PullsRead {
  bool enable = true, brake = true;
};
template <typename Each>
PullsRead read_motor_off_keys(TableReader& t, HardwareParams& h, Each each) {
  const HardwareParams d;
  const auto text = [](auto v) { return fmt::format("{}", v); };
  each(shown(d.pwm_chip),
       [&] { t.string("pwm_chip", h.pwm_chip, absolute_path, "an absolute path (/sys/class/pwm/pwmchipN)"); });
  each(text(d.pwm_channel), [&] { t.integer("pwm_channel", h.pwm_channel, 0, 1023, "PWM channel"); });
  each(text(d.pwm_period_ns),
       [&] { t.integer("pwm_period_ns", h.pwm_period_ns, 1000, 1'000'000'000, "of nanoseconds"); });
  each("\"normal\"", [&] {
    t.choice("pwm_polarity", h.pwm_polarity, {{"normal", PwmPolarity::normal}, {"inversed", PwmPolarity::inversed}});
  });
  each(text(d.duty_at_zero), [&] { t.number("duty_at_zero", h.duty_at_zero, {0, 1}, ""); });
  // A GPIO line's <line>_chip, _line, _active_low and _bias.
  using P = HardwareParams;
  const auto line = [&](const std::string& name, std::string P::*chip, uint32_t P::*offset, bool P::*active_low,
                        GpioBias P::*bias, const char* bias_default_text) {
    each(shown(d.*chip),
         [&] { t.string(name + "_chip", h.*chip, non_empty, "a GPIO chip path, name, number or label"); });
    each(text(d.*offset), [&] { t.integer(name + "_line", h.*offset, 0, 1023, "line offset"); });
    each(shown(d.*active_low), [&] { t.boolean(name + "_active_low", h.*active_low); });
    return each(bias_default_text, [&] { read_bias(t, name + "_bias", h.*bias); });
  };
  PullsRead pulls;
  pulls.enable = line("enable", &P::enable_chip, &P::enable_line, &P::enable_active_low, &P::enable_bias,
                      "the pull towards inactive");
  pulls.brake = line("brake", &P::brake_chip, &P::brake_line, &P::brake_active_low, &P::brake_bias,
                     "the pull towards brake_safe");
  each("\"released\"", [&] { t.choice("brake_safe", h.brake_safe_engaged, {{"released", false}, {"engaged", true}}); });
  return pulls;
}

void read_hardware(TableReader& actuator, HardwareParams& h, bool required) {
  TableReader t = actuator.table("hardware");
  if (required) t.require("wheel_speed_path", "the sysfs attribute with the motor driver's wheel speed");
  read_motor_off_keys(t, h, [](const std::string&, const auto& read) {
    read();
    return true;
  });
  t.number("duty_per_nm", h.duty_per_nm, {-10, 10}, "1/(N m)");
  if (h.duty_per_nm == 0) t.fail("duty_per_nm", "0", "expected a non-zero duty fraction per N m");
  t.string("heartbeat_chip", h.heartbeat_chip, non_empty, "a GPIO chip path, name, number or label");
  t.integer("heartbeat_line", h.heartbeat_line, -1, 1023, "line offset (-1: no heartbeat)");
  check_pull(t, "enable_bias", h.enable_bias, "enable_active_low", h.enable_active_low, false,
             "inactive (motor off)");
  check_pull(t, "brake_bias", h.brake_bias, "brake_active_low", h.brake_active_low, h.brake_safe_engaged,
             h.brake_safe_engaged ? "active (brake_safe = \"engaged\")" : "inactive (brake_safe = \"released\")");
  t.string("wheel_speed_path", h.wheel_speed_path, absolute_path, "an absolute path to a sysfs attribute");
  t.number("wheel_speed_scale", h.wheel_speed_scale, {-1e6, 1e6}, "rad/s per unit");
  if (h.wheel_speed_scale == 0) t.fail("wheel_speed_scale", "0", "expected a non-zero scale");
  t.integer("wheel_speed_stuck_cycles", h.wheel_speed_stuck_cycles, 2, 1000, "number of cycles");
  t.number("wheel_speed_stuck_torque_nm", h.wheel_speed_stuck_torque_nm, {0, 5, true}, "N m");
  t.finish();
}

// The torque range must map into [0, 1] duty: a clamped duty is less torque than the motor
// report says was applied, and in one direction only.
void check_hardware_against_limits(TableReader& actuator, const HardwareParams& h, const Limits& l) {
  TableReader t = actuator.table("hardware");
  const double lo = h.duty_at_zero - std::abs(h.duty_per_nm) * l.max_torque_nm;
  const double hi = h.duty_at_zero + std::abs(h.duty_per_nm) * l.max_torque_nm;
  if (lo < 0 || hi > 1)
    t.fail("duty_per_nm", fmt::format("{:g}", h.duty_per_nm),
           fmt::format("expected duty_at_zero ± |duty_per_nm| · limits.max_torque_nm within [0, 1] (here {:g} ± "
                       "{:g} · {:g} = [{:g}, {:g}]): the duty would clamp before the torque limit",
                       h.duty_at_zero, std::abs(h.duty_per_nm), l.max_torque_nm, lo, hi));
  if (h.wheel_speed_stuck_torque_nm >= l.max_torque_nm)
    t.fail("wheel_speed_stuck_torque_nm", fmt::format("{:g}", h.wheel_speed_stuck_torque_nm),
           "expected less than limits.max_torque_nm = " + fmt::format("{:g}", l.max_torque_nm) +
               " (a stuck speed reading would never be found)");
}

// One pin, one use: a line driven as the enable, the brake or the heartbeat is no other's,
// neither the balancer's own other outputs nor cubed's data-ready input ([data_ready] of the
// cubed.toml beside this file, when there is one: /etc/cubed/cubed.toml). A chip is compared by
// its name as written, "/dev/" left out: "gpiochip0" and "/dev/gpiochip0" are one chip.
std::string chip_name(const std::string& chip) { return chip.rfind("/dev/", 0) == 0 ? chip.substr(5) : chip; }

struct PinUse {
  std::string key;  // the balancer's key, or cubed's file and key
  std::string chip;
  int64_t line;
};

void check_pins(TableReader& actuator, const HardwareParams& h, const std::string& balancer_path) {
  std::vector<PinUse> uses = {{"enable_line", h.enable_chip, h.enable_line},
                              {"brake_line", h.brake_chip, h.brake_line}};
  if (h.heartbeat_line >= 0) uses.push_back({"heartbeat_line", h.heartbeat_chip, h.heartbeat_line});
  const std::string cubed_path = (std::filesystem::path(balancer_path).parent_path() / "cubed.toml").string();
  std::error_code ec;
  if (std::filesystem::exists(cubed_path, ec)) {
    try {
      const config::Config cubed = config::load_config(cubed_path);
      if (cubed.data_ready.kind == config::DataReadyParams::Kind::gpio)
        uses.push_back({cubed_path + "'s data_ready.line (cubed's data-ready input)", cubed.data_ready.chip,
                        cubed.data_ready.line});
    } catch (const std::exception&) {
      // cubed's own file, for cubed --check-config to judge: nothing to compare against.
    }
  }
  TableReader t = actuator.table("hardware");
  for (std::size_t j = 1; j < uses.size(); ++j)
    for (std::size_t i = 0; i < j; ++i)
      if (uses[i].line == uses[j].line && chip_name(uses[i].chip) == chip_name(uses[j].chip)) {
        const bool ours = j < 2 || uses[j].key.rfind("heartbeat", 0) == 0;
        const PinUse& blamed = ours ? uses[j] : uses[i];
        const PinUse& other = ours ? uses[i] : uses[j];
        t.fail(blamed.key, std::to_string(blamed.line),
               fmt::format("expected a line other than {} ({} line {}): one pin, one use", other.key, other.chip, other.line));
      }
}

// --safe-off's reading (balancer_config.hpp, SafeOffConfig): each key on its own.
constexpr int kMaxDroppedLines = 32;

// Parses text, dropping each line toml++ cannot parse (named in problems) until the rest
// parses; nullopt when it never does (no line to blame, or no progress).
std::optional<toml::table> parse_dropping_bad_lines(std::string text, const std::string& name,
                                                    std::vector<std::string>& problems) {
  for (int dropped = 0; dropped <= kMaxDroppedLines; ++dropped) {
    try {
      return config::parse_toml(text, name);
    } catch (const config::ConfigError& e) {
      const uint32_t line = e.position().line;
      size_t begin = 0;
      for (uint32_t l = 1; l < line && begin != std::string::npos; ++l) {
        begin = text.find('\n', begin);
        if (begin != std::string::npos) ++begin;
      }
      const size_t end = begin == std::string::npos ? begin : text.find('\n', begin);
      const size_t length = (end == std::string::npos ? text.size() : end) - std::min(begin, text.size());
      if (line == 0 || begin == std::string::npos || length == 0 || dropped == kMaxDroppedLines) {
        problems.push_back(std::string(e.what()) + "; the file cannot be read as TOML");
        return std::nullopt;
      }
      problems.push_back(fmt::format("{}; line {} ignored, the rest read", e.what(), line));
      text.erase(begin, length);
    }
  }
  return std::nullopt;
}

// Runs one read; a ConfigError becomes a problem line and the value keeps its default.
template <typename Read>
bool leniently(std::vector<std::string>& problems, const std::string& default_text, const Read& read) {
  try {
    read();
    return true;
  } catch (const config::ConfigError& e) {
    problems.push_back(std::string(e.what()) + "; using " + default_text);
    return false;
  }
}

TableReader lenient_table(TableReader& parent, std::string_view key, std::vector<std::string>& problems,
                          bool* unreadable = nullptr) {
  try {
    return parent.table(key);
  } catch (const config::ConfigError& e) {
    problems.push_back(std::string(e.what()) + "; every key of it at its default");
    if (unreadable != nullptr) *unreadable = true;
    return TableReader(parent.file_of(key), nullptr, parent.dotted(key), parent.position_of(key));
  }
}

// A pull the full loader would refuse, or one that could not be read, becomes the pull that
// holds the line at its safe level.
void safe_bias(std::vector<std::string>& problems, const TableReader& t, const std::string& key, GpioBias& bias,
               bool active_low, bool safe_active, bool unreadable) {
  if (!unreadable && pull_holds(bias, active_low, safe_active)) return;
  const GpioBias want = pull_towards(active_low, safe_active);
  if (!unreadable) {
    const config::SourcePosition at = t.position_of(key);
    const std::string where = at.line != 0 ? fmt::format("{}:{}:{}", t.file_of(key), at.line, at.column) : t.file_of(key);
    problems.push_back(fmt::format("{}: {} = {} would pull the line {}: using {}", where, t.dotted(key), shown(bias),
                                   safe_active ? "inactive" : "active", shown(want)));
  }
  bias = want;
}

void read_safe_off_hardware(TableReader& t, HardwareParams& h, std::vector<std::string>& problems) {
  const PullsRead pulls = read_motor_off_keys(
      t, h, [&](const std::string& default_text, const auto& read) { return leniently(problems, default_text, read); });
  safe_bias(problems, t, "enable_bias", h.enable_bias, h.enable_active_low, false, !pulls.enable);
  safe_bias(problems, t, "brake_bias", h.brake_bias, h.brake_active_low, h.brake_safe_engaged, !pulls.brake);
}

BalancerConfig read(const toml::table& root_table, const std::string& name) {
  BalancerConfig c;
  c.path = name;
  TableReader root(name, &root_table, "", {1, 1});
  read_channels(root, c.channels);
  read_gains(root, c.gains);
  read_limits(root, c.limits);
  read_jump_up(root, c.jump_up, c.limits);
  read_identify(root, c.identify, c.limits);
  TableReader actuator = root.table("actuator");
  actuator.choice("kind", c.actuator,
                  {{"simulator", BalancerConfig::ActuatorKind::simulator}, {"hardware", BalancerConfig::ActuatorKind::hardware}});
  read_hardware(actuator, c.hardware, c.actuator == BalancerConfig::ActuatorKind::hardware);
  if (c.actuator == BalancerConfig::ActuatorKind::hardware) {
    check_hardware_against_limits(actuator, c.hardware, c.limits);
    check_pins(actuator, c.hardware, name);
  }
  actuator.finish();
  root.finish();
  check_channel_names(c);
  return c;
}

}  // namespace

void check_channel_names(const BalancerConfig& c) {
  const auto use = [&c](const char* key, const std::string& own, const std::string& name, const char* suffix) {
    return config::ShmNameUse{own.empty() ? "channels.state" : std::string("channels.") + key, name,
                              own.empty() ? std::string("channels.state + \"") + suffix + "\"" : std::string()};
  };
  config::check_shm_names(c.path, {{"channels.state", c.channels.state, ""},
                                   use("command", c.channels.command, c.command_channel(), ".command"),
                                   use("motor", c.channels.motor, c.motor_channel(), ".motor"),
                                   use("controller", c.channels.controller, c.controller_channel(), ".controller")});
}

namespace {

// The safe-off's keys from a document (one file, or the main file and its drop-ins merged);
// `whole`: every file of it was read as TOML without a line dropped.
void read_safe_off_document(const toml::table& doc, bool whole, const std::string& name, SafeOffConfig& out) {
  std::vector<std::string>& problems = out.problems;
  try {
    TableReader root(name, &doc, "", {1, 1});
    bool actuator_unreadable = false;
    TableReader actuator = lenient_table(root, "actuator", problems, &actuator_unreadable);
    whole = whole && !actuator_unreadable;
    // Left out of a file read whole: the loader's default. Otherwise the cube's motor may be there.
    BalancerConfig::ActuatorKind kind =
        whole ? BalancerConfig::ActuatorKind::simulator : BalancerConfig::ActuatorKind::hardware;
    if (actuator.has("kind")) {
      kind = BalancerConfig::ActuatorKind::hardware;  // if it cannot be read
      leniently(problems, "\"hardware\"", [&] {
        actuator.choice("kind", kind, {{"simulator", BalancerConfig::ActuatorKind::simulator},
                                       {"hardware", BalancerConfig::ActuatorKind::hardware}});
      });
    } else if (!whole) {
      problems.push_back(name + ": actuator.kind not found in what could be read: taken as \"hardware\"");
    }
    out.hardware = kind == BalancerConfig::ActuatorKind::hardware;
    if (!out.hardware) return;
    TableReader hardware = lenient_table(actuator, "hardware", problems);
    read_safe_off_hardware(hardware, out.params, problems);
  } catch (const std::exception& e) {
    // Not a ConfigError (those are caught key by key): keep what was read, still drive.
    problems.push_back(name + ": " + e.what() + "; the keys not yet read at their defaults");
    out.hardware = true;
  }
}

}  // namespace

SafeOffConfig parse_safe_off_config(std::string_view text, const std::string& name) {
  SafeOffConfig out;
  const std::optional<toml::table> doc = parse_dropping_bad_lines(std::string(text), name, out.problems);
  if (!doc) {
    out.problems.push_back(name + ": every key at its default, [actuator] kind taken as \"hardware\"");
    return out;
  }
  read_safe_off_document(*doc, out.problems.empty(), name, out);
  return out;
}

SafeOffConfig read_safe_off_config(const std::string& path) {
  // The main file and its drop-ins, as the balancer reads them (a drop-in may move the pins),
  // each file as leniently as one alone: what cannot be read is a problem, never a reason to stop.
  SafeOffConfig out;
  std::vector<std::string> files = {path};
  bool whole = true;
  try {
    for (std::string& f : config::dropin_files(path)) files.push_back(std::move(f));
  } catch (const std::exception& e) {
    out.problems.push_back(std::string(e.what()) + "; no drop-in read");
    whole = false;
  }
  std::optional<toml::table> doc;
  for (const std::string& file : files) {
    std::string text;
    try {
      text = config::read_config_file(file);
    } catch (const std::exception& e) {
      if (files.size() == 1) {  // nothing else to read
        out.problems.push_back(std::string(e.what()) + "; every key at its default, [actuator] kind taken as \"hardware\"");
        return out;
      }
      out.problems.push_back(std::string(e.what()) + "; nothing read from it");
      whole = false;
      continue;
    }
    const size_t before = out.problems.size();
    std::optional<toml::table> layer = parse_dropping_bad_lines(std::move(text), file, out.problems);
    whole = whole && out.problems.size() == before;
    if (!layer) continue;
    if (!doc) doc = std::move(*layer);
    else config::merge_into(*doc, std::move(*layer));
  }
  if (!doc) {
    out.problems.push_back(path + ": every key at its default, [actuator] kind taken as \"hardware\"");
    return out;
  }
  read_safe_off_document(*doc, whole, path, out);
  return out;
}

BalancerConfig parse_balancer_config(std::string_view text, const std::string& name) {
  return read(config::parse_toml(text, name), name);
}

BalancerConfig load_balancer_config(const std::string& path) {
  // The main file and its drop-ins (balancer.toml.d/*.toml, e.g. the designed gains), merged:
  // an error names the file and line that set the key.
  return read(config::read_layered_toml(path).document, path);
}

}  // namespace cubed::balancer
