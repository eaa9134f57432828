#include "cli/command_line.hpp"

#include <unistd.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/version.hpp"

namespace cubed::cli {

void add_version_flag(CLI::App& app, const std::string& detail) {
  std::string text = app.get_name() + " " + kProjectVersion;
  if (!detail.empty()) text += " (" + detail + ")";
  app.set_version_flag("--version", text, "Print the program's name and version and exit");
}

const CLI::Validator& positive() {
  static const CLI::Validator v(
      [](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value) || !(value > 0)) return "expected a number > 0, got " + text;
        return {};
      },
      "> 0");
  return v;
}

CLI::Validator seconds(double min_s, double max_s) {
  const std::string range = fmt::format("[{:g}, {:g}]", min_s, max_s);
  return CLI::Validator(
      [min_s, max_s, range](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value) || value < min_s || value > max_s)
          return fmt::format("expected a finite number of seconds in {}, got {}", range, text);
        return {};
      },
      "S in " + range);
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      app.exit(e, std::cout, std::cerr);  // --help (of the subcommand given) or --version
      return kExitOk;
    }
    // CLI11 checks required options before unknown ones: name an unknown option first, it is
    // the likelier mistake ("--bogus", not "--config is required").
    std::string message = e.what();
    if (const std::vector<std::string> extras = app.remaining(true); !extras.empty()) {
      message = "unknown argument";
      for (const std::string& x : extras) message += " " + x;
    }
    std::cerr << app.get_name() << ": " << message << "\nRun `" << app.get_name() << " --help` for more information.\n";
    return kExitUsage;
  }
}

std::optional<int> check_default_config(const CLI::App& app, bool given, const std::string& path) {
  if (given || ::access(path.c_str(), F_OK) == 0) return std::nullopt;
  std::cerr << app.get_name() << ": " << path << ": no such file (the default configuration); pass --config FILE\n"
            << "Run `" << app.get_name() << " --help` for more information.\n";
  return kExitUsage;
}

CLI::Option* add_check_config_option(CLI::App& app, std::string& path, const std::string& default_path,
                                     const std::string& description) {
  return app.add_option("--check-config", path, description + " (without FILE: " + default_path + ")")
      ->expected(0, 1)
      ->type_name("[FILE]");
}

void resolve_check_config(const CLI::Option& option, std::string& path, const std::string& default_path) {
  if (option.count() > 0 && path.empty()) path = default_path;
}

}  // namespace cubed::cli
