// gpiochip_device_paths() (gpiod_chip.hpp) on libgpiod 2: the /dev scan of its tools
// (tools/tools-common.c: scandir("/dev/", ..., chip_dir_filter, versionsort), the filter
// leaving out symbolic links and asking gpiod_is_gpiochip_device). Alone in this file so that
// the tests link the double's /dev instead (tests/hw/fake_gpiod_v2.cpp).
#include <gpiod.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "hw/gpiod_chip.hpp"

namespace cubed::hw {

std::vector<std::string> gpiochip_device_paths() {
  namespace fs = std::filesystem;
  std::vector<std::string> paths;
  std::error_code ec;
  for (fs::directory_iterator it("/dev", ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_symlink(ec)) continue;
    std::string path = it->path().string();
    if (gpiod_is_gpiochip_device(path.c_str())) paths.push_back(std::move(path));
  }
  // gpiochip2 before gpiochip10, as versionsort orders them.
  std::sort(paths.begin(), paths.end(),
            [](const std::string& a, const std::string& b) { return ::strverscmp(a.c_str(), b.c_str()) < 0; });
  return paths;
}

}  // namespace cubed::hw
