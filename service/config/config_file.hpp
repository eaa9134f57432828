// Reading a configuration file as text, for every program's TOML loader: the path must be a
// regular file no larger than kMaxConfigBytes. Opened without blocking (a FIFO given as the path
// cannot hang start-up) and checked with fstat before a byte is read, so /dev/zero, a FIFO, a
// directory or an oversized file is refused with a ConfigError naming the file and what it is.
#pragma once

#include <cstddef>
#include <string>

namespace cubed::config {

inline constexpr std::size_t kMaxConfigBytes = 1 << 20;  // 1 MiB: the shipped files are ~20 KiB

// Throws ConfigError (file, what was found, what was expected).
[[nodiscard]] std::string read_config_file(const std::string& path);

}  // namespace cubed::config
