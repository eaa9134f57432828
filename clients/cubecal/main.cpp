// cubecal: the commissioning report's calibration (docs/physics.md §7) as a tool. `record`
// captures one pose (or the cube lying on a large face) from the running service's ring; `fit`
// turns the poses and faces into the config's calibration sections.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <stdexcept>

#include "cli/command_line.hpp"
#include "config/config.hpp"
#include "config/config_error.hpp"
#include "fit_command.hpp"
#include "logfmt/format_error.hpp"
#include "record_command.hpp"

int main(int argc, char** argv) {
  using namespace cubed::cubecal;
  CLI::App app{
      "cubecal - calibrate the cube's two LSM9DS0 (docs/physics.md section 7, docs/calibration.md)\n\n"
      "  1. For each pose (-45 -30 -15 0 15 30 45 deg), hold the cube still at the angle and run\n"
      "     cubecal record --angle-deg DEG --out pose_DEG.csv   (10,000 samples, 50 s at 5 ms)\n"
      "  2. For the accelerometer z axes (and so the print tilt theta), lay the cube still on a large\n"
      "     face with z up and run cubecal record --face z-up --out face_z-up.csv, then turn it over\n"
      "     onto the other large face and run cubecal record --face z-down --out face_z-down.csv.\n"
      "     Without them z keeps scale 1 and offset 0 and theta stays uncalibrated (the z offsets read\n"
      "     as tilt: 20 mg on sensor 1 is about 2 deg of theta).\n"
      "  3. Optionally record the cube rocked slowly by hand through +-20 deg for ~20 s\n"
      "     (cubecal record --moving --samples 4000 --out motion.csv) for the gyro z sign and scale.\n"
      "  4. sudo cubecal fit --pose=-45:pose_-45.csv ... \\\n"
      "       --face=z-up:face_z-up.csv --face=z-down:face_z-down.csv\n"
      "     writes the drop-in /etc/cubed/cubed.toml.d/50-calibration.toml (replacing an older one);\n"
      "     sudo systemctl restart cubed applies it. See docs/calibration.md.\n\n"
      "Exit status: 0 ok, 1 refused or failed (the message says why), 2 bad arguments.",
      "cubecal"};
  app.require_subcommand(1);

  RecordOptions rec;
  CLI::App* record = app.add_subcommand("record", "Record raw samples at rest from the running service's ring");
  auto* angle_opt = record->add_option("--angle-deg,--angle", rec.angle_deg, "The pose angle in degrees, for the progress line; "
                                                                  "give it again to fit as --pose=DEG:FILE")
                        ->check(CLI::Range(-90.0, 90.0));
  std::string face_text;
  auto* face_opt =
      record->add_option("--face", face_text, "A face recording instead of a pose: the cube lying still on a large "
                                              "face, z-up or z-down (z is the cube's axis, normal to the large "
                                              "faces). Refused unless the first second reads |z| >= 0.8 g and |x|, "
                                              "|y| <= 0.2 g on both chips. Fit it as --face=z-up:FILE")
          ->check(CLI::IsMember({"z-up", "z-down"}))
          ->excludes(angle_opt);
  record
      ->add_option("--samples", rec.samples,
                   "How many samples (default 10000: 50 s at 5 ms, docs/physics.md section 7)")
      ->check(CLI::Range(uint64_t{10}, uint64_t{10'000'000}));
  record->add_option("--out", rec.out_path, "Raw-log CSV to write")->required();
  record->add_option("--shm", rec.shm_name, "State segment name (default /cubed.state)");
  record->add_option("--max-accel-sd-mg", rec.limits.accel_sd_mg, "Refuse above this accelerometer standard "
                                                                  "deviation per axis (mg)");
  record->add_option("--max-gyro-sd-dps", rec.limits.gyro_sd_dps, "Refuse above this gyro standard deviation per "
                                                                  "axis (dps)");
  record->add_flag("--moving", rec.moving, "Record motion on purpose (for fit --motion): no stillness check")
      ->excludes(face_opt);

  FitOptions fit;
  std::vector<std::string> pose_texts;
  std::string motion, plot;
  CLI::App* fit_cmd = app.add_subcommand("fit", "Fit the calibration from recorded poses and faces");
  fit.config_path = cubed::config::kDefaultConfigPath;
  auto* fit_config = fit_cmd->add_option("--config", fit.config_path,
                                         "The service's TOML config and its drop-ins (geometry, g, mounting signs); "
                                         "the calibration drop-in goes beside it")
                         ->capture_default_str();
  fit_cmd->add_option("--pose", pose_texts, "DEG:FILE, one per pose; write --pose=-45:FILE for negative angles")
      ->required();
  std::vector<std::string> face_texts;
  fit_cmd->add_option("--face", face_texts, "z-up:FILE and z-down:FILE, the two face recordings (give both, once "
                                            "each): fit the accelerometer z axes, so theta is calibrated; "
                                            "without them z keeps scale 1, offset 0")
      ->type_name("z-up|z-down:FILE");
  fit_cmd->add_option("--out", fit.out_path, "Write the calibration TOML ([calibration.sensorN.accel|gyro]) here "
                                             "instead of the drop-in CONFIG.d/50-calibration.toml");
  fit_cmd->add_option("--motion", motion, "Raw log of the cube rocked by hand: fits gyro z sign and scale");
  fit_cmd->add_option("--plot", plot, "SVG of raw means with fitted lines and angle error per pose");

  cubed::cli::add_version_flag(app);
  if (const auto status = cubed::cli::parse(app, argc, argv)) return *status;
  try {
    if (*record) {
      if (!face_text.empty()) rec.face = cubed::offline::face_from_name(face_text);
      return run_record(rec, std::cerr, std::cerr);  // progress is not data: stdout stays clean
    }
    if (const auto status = cubed::cli::check_default_config(app, fit_config->count() > 0, fit.config_path))
      return *status;
    for (const std::string& t : pose_texts) fit.poses.push_back(parse_pose_arg(t));
    for (const std::string& t : face_texts) fit.faces.push_back(parse_face_arg(t));
    if (!motion.empty()) fit.motion_path = motion;
    if (!plot.empty()) fit.plot_path = plot;
    const FitOutcome outcome = run_fit(fit, std::cout);
    if (fit.out_path.empty())
      std::cout << fmt::format("Wrote {}: `sudo systemctl restart cubed` applies it (`cubed --check-config {}` "
                               "lists the files it reads).\n",
                               outcome.written, fit.config_path);
    else
      std::cout << fmt::format("Wrote {}.\n", outcome.written);
    return 0;
  } catch (const cubed::config::ConfigError& e) {
    std::cerr << "cubecal: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cubecal: " << e.what() << '\n';
    return 1;
  }
}
