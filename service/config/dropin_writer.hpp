// Writing a drop-in for the tools that produce configuration (cubecal fit: 50-calibration.toml,
// cubeid fit: 60-model.toml): into <main>.d/ beside the main file, created if missing, through
// a temporary file in that directory renamed over the old drop-in. A reader (the service at
// start-up, --check-config) so sees the old file or the new one, never half of one; a failed
// write leaves the old drop-in in place. The temporary's name starts with "." and does not end
// in ".toml", so a crash cannot leave something the loader reads.
#pragma once

#include <string>

namespace cubed::config {

// Conventional names: the order of the digits is the order of the layers.
inline constexpr const char* kCalibrationDropIn = "50-calibration.toml";
inline constexpr const char* kModelDropIn = "60-model.toml";

// Writes `text` as `path` atomically (temporary + fsync + rename + fsync of the directory),
// mode 0644: the service's own user must read it. Throws std::runtime_error naming the path and
// the cause (with a hint to run as root or pass --out when permission is denied).
void write_file_atomically(const std::string& path, const std::string& text);

// What a tool's --out names: a regular file (or a new one) is written atomically as above, so an
// interrupted fit never leaves half a table; anything else that exists (/dev/stdout, a pipe) is
// written straight through. Throws std::runtime_error naming the path and the cause.
void write_output_file(const std::string& path, const std::string& text);

// dropin_directory(main_path) + "/" + name, the directory created (0755) if missing; returns
// the path written.
std::string write_dropin(const std::string& main_path, const std::string& name, const std::string& text);

}  // namespace cubed::config
