// accuracy: the estimator against the simulator's truth. For each scenario that
// scripts/accuracy.sh ran through cube-sim (DIR/<name>.raw.csv, DIR/<name>.truth.csv) it replays
// the raw log in the three estimator modes through the service's own path
// (offline/replay_log.hpp; the model mode takes the log's drive columns as its inputs and
// [estimator.model]'s parameters, for sim.toml the simulated plant's), with the calibration
// fitted from the static poses as docs/physics.md §7 describes, by cubecal's own fit (the one an
// operator runs: offline/pose_fit.hpp),
// and prints RMS / max error and delay per output, writes the table as JSON and SVG plots.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <cubed/shm/layout.hpp>

#include "config/config.hpp"
#include "error_metrics.hpp"
#include "logfmt/state_log.hpp"
#include "offline/pose_fit.hpp"  // the operator's: cubecal fit runs it
#include "offline/replay_log.hpp"
#include "raw_samples.hpp"       // cubecal's reader of a raw log
#include "svg_plot.hpp"

namespace {

using namespace cubed;

constexpr double kDeg = 180.0 / std::numbers::pi;

struct Track {
  std::vector<double> t_s, phi, phi_dot, phi_ddot, theta;
  std::vector<bool> valid;
};

std::string file_name(const std::string& scenario) {
  std::string s = scenario;
  for (char& c : s) {
    if (c == ':') c = '_';
  }
  return s;
}

Track read_track(const std::string& path, bool has_status) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open for reading", path));
  logfmt::StateLogReader reader(in, path);
  Track t;
  logfmt::StateRow row;
  int64_t t0 = 0;
  while (reader.next(row)) {
    if (t.t_s.empty()) t0 = row.t_ns;
    t.t_s.push_back(static_cast<double>(row.t_ns - t0) * 1e-9);
    t.phi.push_back(row.phi);
    t.phi_dot.push_back(row.phi_dot);
    t.phi_ddot.push_back(row.phi_ddot);
    t.theta.push_back(row.theta);
    t.valid.push_back(!has_status || (static_cast<uint32_t>(reader.extra("status")) & shm::kValid) != 0);
  }
  return t;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

struct Quantity {
  const char* key;
  const char* unit;
  double scale;  // SI → reported unit
  std::vector<double> Track::*member;
};
const Quantity kQuantities[] = {{"phi", "deg", kDeg, &Track::phi},
                                {"phi_dot", "deg/s", kDeg, &Track::phi_dot},
                                {"phi_ddot", "rad/s^2", 1.0, &Track::phi_ddot},
                                {"theta", "deg", kDeg, &Track::theta}};

struct ModeRun {
  const char* name;   // table, JSON key, DIR/NAME.<name>.csv
  estimator::Mode mode;
  const char* color;  // its line in the plots (ColorBrewer Dark2)
};
const ModeRun kModes[] = {{"baseline", estimator::Mode::baseline, "#d95f02"},
                          {"fused", estimator::Mode::fused, "#1b9e77"},
                          {"model", estimator::Mode::model, "#7570b3"}};
constexpr std::size_t kModeCount = std::size(kModes);

void plot(const std::string& dir, const std::string& scenario, const Quantity& q, const Track& truth,
          const Track (&tracks)[kModeCount]) {
  accuracy::Plot p;
  p.title = fmt::format("{}: {} estimate vs truth (invalid samples left out)", scenario, q.key);
  p.x_label = "time since the first edge, s";
  p.y_label = fmt::format("{}, {}", q.key, q.unit);
  auto series = [&](const char* name, const char* color, const Track& t) {
    accuracy::Series s{name, color, t.t_s, {}};
    for (std::size_t i = 0; i < t.t_s.size(); ++i) {
      s.y.push_back(t.valid[i] ? (t.*q.member)[i] * q.scale : std::numeric_limits<double>::quiet_NaN());
    }
    return s;
  };
  p.series = {series("truth", "#000000", truth)};
  for (std::size_t m = 0; m < kModeCount; ++m) p.series.push_back(series(kModes[m].name, kModes[m].color, tracks[m]));
  accuracy::write_svg(p, fmt::format("{}/{}.{}.svg", dir, file_name(scenario), q.key));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "accuracy - estimator accuracy against the cube simulator's truth (run by `make accuracy`)\n\n"
      "Expects, for every --scenario NAME, DIR/NAME.raw.csv and DIR/NAME.truth.csv from cube-sim\n"
      "(':' in NAME written as '_'). Fits the calibration from the --pose scenarios (static:DEG,\n"
      "angle taken from their truth) as docs/physics.md section 7 describes (least-squares line\n"
      "per in-plane accelerometer axis, gyro offsets at rest; gyro scales keep the config's) and\n"
      "the accelerometer z axes from the two --face scenarios (face:z-up, face:z-down; without\n"
      "them z keeps the config's and theta carries the z offsets), replays every\n"
      "raw log in baseline, fused and model mode through the service's own estimator path, and writes\n"
      "DIR/NAME.MODE.csv, DIR/NAME.QUANTITY.svg and the table (stdout and --json).\n"
      "The model mode takes the config's [estimator.model] (sim.toml: the simulated plant's values)\n"
      "and the raw log's drive columns (cube-sim writes them) as its inputs; it is not valid on\n"
      "rows without them (a log without drive columns: 0% valid).\n"
      "The first table's errors are over every sample after the first 0.5 s, valid or not, with the\n"
      "share of invalid samples and the longest run of them; the second's over the samples the\n"
      "estimator marked valid. The delay is the shift of the\n"
      "estimate against the truth that minimises the RMS error (positive = late; nan where the\n"
      "truth hardly moves). A second table leaves out 0.5 s after every step of the true phi_dot\n"
      "(taps, floor impacts).",
      "accuracy"};
  std::string config_path, dir, json_path;
  std::vector<std::string> scenarios, poses, faces;
  bool config_calibration = false;
  app.add_option("--config", config_path, "cubed TOML configuration (config/sim.toml)")->required();
  app.add_option("--dir", dir, "Directory with the cube-sim logs; outputs go here too")->required();
  app.add_option("--scenario", scenarios, "Scenario names, in table order")->required();
  app.add_option("--pose", poses, "static:DEG scenarios to fit the calibration from (default: none = config's)");
  app.add_option("--face", faces, "face:z-up and face:z-down, both: fit the accelerometer z axes (theta) from them")
      ->check(CLI::IsMember({"face:z-up", "face:z-down"}));
  app.add_option("--json", json_path, "Table as JSON (default DIR/accuracy.json)");
  app.add_flag("--config-calibration", config_calibration, "Use the config's calibration even if --pose is given");
  CLI11_PARSE(app, argc, argv);
  if (json_path.empty()) json_path = dir + "/accuracy.json";

  try {
    config::Config cfg;
    try {
      cfg = config::load_config(config_path);
    } catch (const config::ConfigError& e) {
      std::cerr << "accuracy: " << e.what() << '\n';
      return config::kConfigErrorExitStatus;
    }
    estimator::Calibration calibration = cfg.calibration;
    nlohmann::json report;
    report["config"] = config_path;
    report["calibration"] = "config";
    if (!poses.empty() && !config_calibration) {
      // The operator's fit, exactly as `cubecal fit --pose DEG:FILE ... --face z-up:FILE ...`
      // runs it (offline/pose_fit.hpp), with each pose's angle from the simulator's truth.
      std::vector<offline::PoseRecording> fit_from;
      for (const std::string& p : poses) {
        const Track truth = read_track(fmt::format("{}/{}.truth.csv", dir, file_name(p)), false);
        const std::string raw = fmt::format("{}/{}.raw.csv", dir, file_name(p));
        fit_from.push_back({mean(truth.phi), raw, cubecal::read_raw_samples(raw)});
      }
      const bool with_faces = std::count(faces.begin(), faces.end(), "face:z-up") > 0 &&
                              std::count(faces.begin(), faces.end(), "face:z-down") > 0;
      if (!faces.empty() && !with_faces) throw std::invalid_argument("--face: give both face:z-up and face:z-down");
      std::vector<offline::FaceRecording> face_logs;
      if (with_faces) {
        for (const auto& [face, scenario] :
             {std::pair{offline::Face::z_up, "face:z-up"}, {offline::Face::z_down, "face:z-down"}}) {
          const std::string raw = fmt::format("{}/{}.raw.csv", dir, file_name(scenario));
          face_logs.push_back({face, raw, cubecal::read_raw_samples(raw)});
        }
      }
      calibration = offline::fit_poses(fit_from, cfg.calibration, cfg.estimator, face_logs).calibration;
      report["calibration"] = with_faces ? "fitted from static poses and the two faces" : "fitted from static poses";
      std::cout << "Calibration fitted from " << poses.size() << " static poses"
                << (with_faces ? " and the two faces" : "") << " (cube = sign*scale*chip + offset):\n";
      for (std::size_t s = 0; s < 2; ++s) {
        for (std::size_t a = 0; a < 2; ++a) {
          const auto& ax = calibration.sensor[s].accel.axis[a];
          std::cout << fmt::format("  sensor{} accel {}: sign {:+.0f} scale {:.5f} offset {:+.5f} m/s^2\n", s + 1,
                                   "xy"[a], ax.sign, ax.scale, ax.offset);
          report["fitted"][fmt::format("sensor{}", s + 1)]["accel"]["xy"[a] + std::string()] = {
              {"sign", ax.sign}, {"scale", ax.scale}, {"offset_mps2", ax.offset}};
        }
        if (with_faces) {
          const auto& z = calibration.sensor[s].accel.axis[2];
          std::cout << fmt::format("  sensor{} accel z: sign {:+.0f} scale {:.5f} offset {:+.5f} m/s^2\n", s + 1,
                                   z.sign, z.scale, z.offset);
          report["fitted"][fmt::format("sensor{}", s + 1)]["accel"]["z"] = {
              {"sign", z.sign}, {"scale", z.scale}, {"offset_mps2", z.offset}};
        }
        const auto& gz = calibration.sensor[s].gyro.axis[2];
        std::cout << fmt::format("  sensor{} gyro z: offset {:+.3f} deg/s\n", s + 1, gz.offset * kDeg);
        report["fitted"][fmt::format("sensor{}", s + 1)]["gyro_z_offset_rad_s"] = gz.offset;
      }
    }

    const std::string header = fmt::format(
        "{:<12} {:<5} {:>6} | {:>15} {:>7} | {:>15} {:>7} | {:>15} {:>7} | {:>13}\n", "scenario", "mode",
        "valid", "phi deg rms/max", "lag ms", "phi_dot d/s", "lag ms", "phi_ddot r/s2", "lag ms", "theta deg");
    // Every sample after the warm-up counts in the first table, valid or not: what a controller
    // that rides through invalid samples on the last published state actually gets.
    constexpr double kWarmupS = 0.5;
    std::string all_table, valid_table;
    const double period_ms = cfg.service.period_ms;
    // Taps (balance) and floor impacts (fall, jumpup) are steps of phi_dot; how long after one
    // the error is counted as its transient in the second table.
    constexpr double kTransientS = 0.5;
    std::string quiet_table;
    std::string no_drive;  // scenarios with rows the model mode had no valid input for
    for (const std::string& scenario : scenarios) {
      const std::string base = fmt::format("{}/{}", dir, file_name(scenario));
      const Track truth = read_track(base + ".truth.csv", false);
      const std::vector<bool> transient = accuracy::transient_mask(truth.t_s, truth.phi_dot, truth.phi_ddot, kTransientS);
      std::size_t transient_count = 0;
      for (bool b : transient) transient_count += b;
      Track tracks[kModeCount];
      for (std::size_t m = 0; m < kModeCount; ++m) {
        const char* mode_name = kModes[m].name;
        estimator::Params params = cfg.estimator;
        params.mode = kModes[m].mode;
        const std::string raw_path = base + ".raw.csv", est_path = fmt::format("{}.{}.csv", base, mode_name);
        std::ifstream raw(raw_path, std::ios::binary);
        if (!raw) throw std::runtime_error(fmt::format("{}: cannot open for reading", raw_path));
        std::ofstream est(est_path, std::ios::binary | std::ios::trunc);
        const replay::ReplaySummary summary = replay::replay_log(raw, raw_path, est, params, calibration);
        est.close();
        tracks[m] = read_track(est_path, true);
        if (tracks[m].t_s.size() != truth.t_s.size()) {
          throw std::runtime_error(fmt::format("{}: {} rows, truth has {}", est_path, tracks[m].t_s.size(),
                                               truth.t_s.size()));
        }
        std::size_t valid = 0;
        for (bool v : tracks[m].valid) valid += v;
        nlohmann::json& row = report["scenarios"][scenario][mode_name];
        row["samples"] = truth.t_s.size();
        row["valid"] = valid;
        if (kModes[m].mode == estimator::Mode::model) {
          row["drive_valid"] = summary.drive_valid;
          if (summary.drive_valid < summary.rows) {
            no_drive += fmt::format(" {} {}/{}", scenario, summary.rows - summary.drive_valid, summary.rows);
          }
        }
        std::vector<bool> after_warmup(truth.t_s.size());
        for (std::size_t i = 0; i < after_warmup.size(); ++i) after_warmup[i] = truth.t_s[i] >= kWarmupS;
        const accuracy::Validity v = accuracy::validity(tracks[m].valid, after_warmup);
        row["after_warmup"]["samples"] = v.counted;
        row["after_warmup"]["invalid"] = v.invalid;
        row["after_warmup"]["longest_invalid_run"] = v.longest_run;
        std::string line = fmt::format("{:<12} {:<5} {:>5.1f}%", scenario, mode_name,
                                       100.0 * static_cast<double>(valid) / static_cast<double>(truth.t_s.size()));
        std::string all_line = fmt::format("{:<12} {:<5} {:>5.2f}% {:>4}", scenario, mode_name,
                                           100.0 * static_cast<double>(v.invalid) / static_cast<double>(std::max<std::size_t>(v.counted, 1)),
                                           v.longest_run);
        for (const Quantity& q : kQuantities) {
          std::vector<double> e = tracks[m].*q.member, t = truth.*q.member;
          for (double& x : e) x *= q.scale;
          for (double& x : t) x *= q.scale;
          const accuracy::ErrorFigures f = accuracy::error_figures(e, t, tracks[m].valid);
          const accuracy::ErrorFigures a = accuracy::error_figures(e, t, after_warmup);
          row[q.key] = {{"unit", q.unit},       {"rms", f.rms}, {"max", f.max_abs}, {"lag_samples", f.lag_samples},
                        {"lag_ms", f.lag_samples * period_ms}, {"count", f.count}};
          row["after_warmup"][q.key] = {{"unit", q.unit}, {"rms", a.rms}, {"max", a.max_abs},
                                        {"lag_ms", a.lag_samples * period_ms}, {"count", a.count}};
          if (q.member == &Track::theta) {
            line += fmt::format(" | {:>6.3f}/{:<6.3f}", f.rms, f.max_abs);
            all_line += fmt::format(" | {:>6.3f}/{:<6.3f}", a.rms, a.max_abs);
          } else {
            line += fmt::format(" | {:>7.4f}/{:<7.3f} {:>7.2f}", f.rms, f.max_abs, f.lag_samples * period_ms);
            all_line += fmt::format(" | {:>7.4f}/{:<7.3f} {:>7.2f}", a.rms, a.max_abs, a.lag_samples * period_ms);
          }
        }
        valid_table += line + '\n';
        all_table += all_line + '\n';
        if (transient_count > 0) {
          std::vector<bool> quiet = tracks[m].valid;
          for (std::size_t i = 0; i < quiet.size(); ++i) quiet[i] = quiet[i] && !transient[i];
          std::string qline = fmt::format("{:<12} {:<5} {:>5.1f}%", scenario, mode_name,
                                          100.0 * static_cast<double>(transient_count) / static_cast<double>(quiet.size()));
          for (const Quantity& q : kQuantities) {
            std::vector<double> e = tracks[m].*q.member, t = truth.*q.member;
            for (double& x : e) x *= q.scale;
            for (double& x : t) x *= q.scale;
            const accuracy::ErrorFigures f = accuracy::error_figures(e, t, quiet);
            row["outside_transients"][q.key] = {{"rms", f.rms}, {"max", f.max_abs}, {"lag_ms", f.lag_samples * period_ms}};
            if (q.member != &Track::theta) {
              qline += fmt::format(" | {:>7.4f}/{:<7.3f} {:>7.2f}", f.rms, f.max_abs, f.lag_samples * period_ms);
            }
          }
          quiet_table += qline + '\n';
        }
      }
      for (const Quantity& q : kQuantities) {
        if (q.member != &Track::theta) plot(dir, scenario, q, truth, tracks);
      }
    }
    std::cout << fmt::format("\nEvery sample after the first {} s (valid or not; 'invalid' = share not valid, 'run' = "
                             "longest run of invalid samples):\n", kWarmupS);
    std::cout << fmt::format("{:<12} {:<5} {:>6} {:>4} | {:>15} {:>7} | {:>15} {:>7} | {:>15} {:>7} | {:>13}\n",
                             "scenario", "mode", "invalid", "run", "phi deg rms/max", "lag ms", "phi_dot d/s", "lag ms",
                             "phi_ddot r/s2", "lag ms", "theta deg");
    std::cout << all_table;
    std::cout << "\nValid samples only:\n" << header << valid_table;
    // The model mode's valid share is lower where the drive could not be its input (stale or
    // absent: offline/drive_input.hpp); its errors are over its own valid samples, as for the others.
    std::cout << fmt::format("\nmodel: [estimator.model] of {}, inputs from the raw logs' drive columns;\n"
                             "  rows without a valid drive input (stale, absent):{}\n",
                             config_path, no_drive.empty() ? " none" : no_drive);
    if (!quiet_table.empty()) {
      std::cout << fmt::format("\nOutside transients (leaving out {} s after each step of the true phi_dot: taps, "
                               "impacts; 'left out' = share of samples):\n", kTransientS);
      std::cout << fmt::format("{:<12} {:<5} {:>6} | {:>15} {:>7} | {:>15} {:>7} | {:>15} {:>7}\n", "scenario",
                               "mode", "left out", "phi deg rms/max", "lag ms", "phi_dot d/s", "lag ms",
                               "phi_ddot r/s2", "lag ms");
      std::cout << quiet_table;
    }
    std::ofstream json(json_path, std::ios::binary | std::ios::trunc);
    json << report.dump(2) << '\n';
    if (!json) throw std::runtime_error(fmt::format("{}: cannot write", json_path));
    std::cout << fmt::format("\nTable: {}; plots: {}/*.svg\n", json_path, dir);
  } catch (const std::exception& e) {
    std::cerr << "accuracy: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
