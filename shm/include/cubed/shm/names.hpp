#pragma once
// The names of the segment and the channels: POSIX shm names ("/" then the object's name in
// /dev/shm, shm_open(3)), short enough that the object's name and its writer's lock file
// (<lock dir>/<name>.lock, writer.hpp) each fit in NAME_MAX. Every name a program derives
// (state + ".motor", ".command", ".controller") must pass the same check before it is used.
#include <climits>
#include <cstddef>
#include <string>
#include <string_view>

namespace cubed::shm {

inline constexpr std::string_view kLockSuffix = ".lock";
// Characters after the "/": the lock file's name, these and ".lock", is at most NAME_MAX.
inline constexpr std::size_t kMaxNameChars = NAME_MAX - kLockSuffix.size();

[[nodiscard]] constexpr bool valid_name(std::string_view name) noexcept {
  return name.size() >= 2 && name.size() <= 1 + kMaxNameChars && name.front() == '/' &&
         name.find('/', 1) == std::string_view::npos;
}

// What valid_name() expects, for error messages.
[[nodiscard]] inline std::string name_rule() {
  return "\"/\" then 1.." + std::to_string(kMaxNameChars) +
         " characters without another \"/\" (NAME_MAX " + std::to_string(NAME_MAX) +
         " for the object and its writer's lock file, name + \".lock\")";
}

}  // namespace cubed::shm
