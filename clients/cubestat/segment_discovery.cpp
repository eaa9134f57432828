#include "segment_discovery.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include <toml++/toml.h>

#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "config/config_layers.hpp"
#include "snapshot.hpp"

namespace cubed::cubestat {

std::optional<std::string> segment_name_from_config(const std::string& path) {
  toml::table config;
  try {
    // With its drop-ins, as the service reads it: one of them may rename the segment.
    config = config::read_layered_toml(path).document;
  } catch (const config::ConfigError& e) {
    throw std::runtime_error(std::string(e.what()) + " (the service configuration, --config)");
  }
  const toml::node_view<toml::node> name = config["shm"]["name"];
  if (!name) return std::nullopt;
  if (!name.is_string())
    throw std::runtime_error(config::file_of(*name.node(), path) + ": shm.name: expected a string such as \"/cubed.state\"");
  return name.value<std::string>();
}

std::vector<FoundSegment> find_segments(const std::string& shm_dir) {
  std::vector<FoundSegment> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(shm_dir, ec)) {
    // Regular files only: a FIFO or a device there must not hang or mislead the listing.
    if (!entry.is_regular_file(ec) || entry.is_symlink(ec)) continue;
    const std::string name = "/" + entry.path().filename().string();
    try {
      const shm::SegmentReader reader = shm::SegmentReader::open(name);
      // A writer killed with -9 leaves its segment "running": say whether its process lives.
      const shm::WriterCheck check = reader.check_writer();
      const std::string state = check == shm::WriterCheck::gone ? std::string("gone (its process is dead)")
                                                                : writer_state_name(reader.writer_state());
      found.push_back({name, state, static_cast<int>(reader.header().writer_pid), check == shm::WriterCheck::gone});
    } catch (const shm::SegmentError&) {
      // Not a cubed state segment (another program's, a channel, an older ABI): not listed.
    }
  }
  std::sort(found.begin(), found.end(), [](const FoundSegment& a, const FoundSegment& b) {
    return a.gone != b.gone ? !a.gone : a.name < b.name;
  });
  return found;
}

bool segment_missing(const std::string& name, const std::string& shm_dir) {
  struct stat st {};
  return lstat((shm_dir + name).c_str(), &st) != 0;
}

}  // namespace cubed::cubestat
