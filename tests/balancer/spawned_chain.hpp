// What the tests that run the real binaries (cubed, cube-balancer) share: where the sources
// and the test's work directory are, a log's tail for a failure message, and config/sim.toml
// with one line changed.
#pragma once

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace cubed::test {

inline std::string source_dir() { return std::getenv("CUBED_SOURCE_DIR"); }
inline std::string work_dir() { return std::string(std::getenv("CUBED_BINARY_DIR")) + "/tests/balancer"; }

inline std::string tail(const std::string& path, std::size_t max = 2000) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  return text.size() > max ? text.substr(text.size() - max) : text;
}

// config/sim.toml with the first line that starts with `key =` replaced by `line`, written to
// the work directory as `file`; its path.
inline std::string sim_config_with(const std::string& key, const std::string& line, const std::string& file) {
  std::ifstream in(source_dir() + "/config/sim.toml");
  std::stringstream out;
  bool replaced = false;
  for (std::string l; std::getline(in, l);) {
    if (!replaced && l.rfind(key + " =", 0) == 0) {
      l = line;
      replaced = true;
    }
    out << l << '\n';
  }
  EXPECT_TRUE(replaced) << "config/sim.toml has no " << key << " line";
  const std::string path = work_dir() + "/" + file;
  std::ofstream(path) << out.str();
  return path;
}

}  // namespace cubed::test
