#pragma once
// Which segment cubestat shows: the one --shm names, else the [shm] name of the service's
// configuration (--config, default /etc/cubed/cubed.toml when it exists), else the default
// name. When that segment does not exist, the cubed segments that do are listed, so an operator
// who started the service with another name finds it.
#include <optional>
#include <string>
#include <vector>

namespace cubed::cubestat {

inline constexpr const char* kDefaultServiceConfig = "/etc/cubed/cubed.toml";

// [shm] name of a cubed TOML file and its drop-ins (PATH.d/*.toml, as the service merges them).
// Throws std::runtime_error naming the file (and line, or key) when one cannot be read or
// parsed, or the key is not a string; nullopt when none has such a key.
[[nodiscard]] std::optional<std::string> segment_name_from_config(const std::string& path);

struct FoundSegment {
  std::string name;   // e.g. "/cubed.state"
  std::string state;  // the writer's state as cubestat names it (running, stopped, ...)
  int pid = 0;        // the writer's pid from the header
  bool gone = false;  // the header names a writer whose process is dead (killed with -9)
};

// The POSIX shared-memory objects under shm_dir (Linux: /dev/shm) that open as cubed state
// segments (magic and ABI checked by the reader): those whose writer lives first, each group
// sorted by name, so the segment an operator is looking for is not hidden behind the debris of
// killed writers.
[[nodiscard]] std::vector<FoundSegment> find_segments(const std::string& shm_dir = "/dev/shm");

// True when no object of that name exists (as opposed to one that exists but is refused).
[[nodiscard]] bool segment_missing(const std::string& name, const std::string& shm_dir = "/dev/shm");

}  // namespace cubed::cubestat
