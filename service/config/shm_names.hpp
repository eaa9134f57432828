// The shared-memory names a program takes from its configuration (and --shm), and those it
// derives from them (state + ".motor", ".command", ".controller"), checked at start-up against
// the one rule of cubed::shm (names.hpp: NAME_MAX with the writer's lock file included): a name
// too long for its lock file or its derivations is a configuration error, never a follower that
// stays silently absent.
#pragma once

#include <string>
#include <vector>

namespace cubed::config {

struct ShmNameUse {
  std::string key;      // the dotted key the name comes from, e.g. "shm.name"
  std::string name;     // the name the program will open
  std::string derived;  // how it was derived, e.g. "shm.name + \".motor\""; "" = the key's own value
};

// Throws ConfigError naming `file`, the key, the name's length and the rule, for the first
// name that is not valid.
void check_shm_names(const std::string& file, const std::vector<ShmNameUse>& uses);

}  // namespace cubed::config
