// The command-line conventions every cubed tool follows, so an operator's scripts can rely on
// them (tests/cli checks each installed program):
//   exit 0   success, and --help and --version (printed on stdout);
//   exit 1   a runtime failure (a device, a file, the segment), explained on stderr;
//   exit 2   a usage or configuration error, explained on stderr with a pointer to --help.
// CLI11 on its own exits with its internal codes (105–109) and only where the tool lets it.
// Flag names carry their unit where it is not SI (--max-phi-deg, --period-ms, --angle-deg);
// seconds, rad, rad/s and N m go unsuffixed (--wait, --duration, --max-phi-dot, --step).
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace cubed::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// "--version": prints "PROGRAM VERSION" (the CMake project's version) and, if given, detail in
// parentheses after it (e.g. the libgpiod the program loaded).
void add_version_flag(CLI::App& app, const std::string& detail = {});

// A number > 0 ("expected a number > 0, got 0"; CLI::PositiveNumber quotes DBL_MAX instead).
const CLI::Validator& positive();

// Seconds that become int64 nanoseconds (a sleep, a deadline, a count of periods): a finite
// number in [min_s, max_s] ("expected a finite number of seconds in [0, 86400], got inf").
// CLI::Range lets NaN through (every comparison with it is false), and a cast of NaN or of a
// value past 9.2e9 s to int64 is undefined behaviour.
CLI::Validator seconds(double min_s, double max_s);

// Parses argv. Returns nothing when the program should go on; otherwise the exit status:
// 0 after --help or --version (on stdout), 2 after a usage error (on stderr, "PROGRAM: ERROR"
// and "Run `PROGRAM --help` for more information.").
std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);

// For a --config that defaults to a file under /etc/cubed (given: whether the option was on
// the command line): when it was not given and the default does not exist, says so on stderr
// ("PROGRAM: PATH: no such file (the default configuration); pass --config FILE") and returns
// kExitUsage; otherwise nothing, and the loader reports whatever else is wrong with the file.
std::optional<int> check_default_config(const CLI::App& app, bool given, const std::string& path);

// "--check-config [FILE]": validate FILE, or without one the default configuration (so an
// operator, and a test, can ask a program which file it reads by default: it names it). After
// parse, resolve_check_config() fills path with the default when the option came without FILE.
CLI::Option* add_check_config_option(CLI::App& app, std::string& path, const std::string& default_path,
                                     const std::string& description);
void resolve_check_config(const CLI::Option& option, std::string& path, const std::string& default_path);

}  // namespace cubed::cli
