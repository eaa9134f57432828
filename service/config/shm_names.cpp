#include "config/shm_names.hpp"

#include <cubed/shm/names.hpp>

#include "config/config_error.hpp"

namespace cubed::config {

void check_shm_names(const std::string& file, const std::vector<ShmNameUse>& uses) {
  for (const ShmNameUse& use : uses) {
    if (shm::valid_name(use.name)) continue;
    const std::string found = "\"" + use.name + "\" (" + std::to_string(use.name.size()) + " characters" +
                              (use.derived.empty() ? std::string() : ", derived as " + use.derived) + ")";
    throw ConfigError(file, {}, use.key, found, "expected a POSIX shared-memory name: " + shm::name_rule());
  }
}

}  // namespace cubed::config
