// A file's text, and its first line (a sysfs attribute's value), for the tests' checks and
// failure messages.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace cubed::test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string first_line(const std::filesystem::path& p) {
  const std::string s = slurp(p);
  return s.substr(0, s.find('\n'));
}

}  // namespace cubed::test
