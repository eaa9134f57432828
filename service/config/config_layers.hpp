// A configuration as layers: the main file, then every drop-in `*.toml` in the directory beside
// it named after it plus ".d" (/etc/cubed/cubed.toml.d/ for /etc/cubed/cubed.toml), in byte
// order of the file names, merged into one TOML document. A later file's key replaces the
// earlier value; tables merge key by key, at every depth; an array is a value and is replaced
// whole. Only names ending in ".toml" are read, so a package manager's .dpkg-old or .dpkg-dist,
// an editor's backup~ or a README in the directory is never configuration. A missing directory
// means no drop-ins.
//
// Every value keeps the source region of the file it came from (toml++ moves it with the node),
// so a later error about a key names the file and line that set it; file_of() reads it back.
#pragma once

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "config/config_error.hpp"

namespace cubed::config {

// "<main>.d"
[[nodiscard]] std::string dropin_directory(const std::string& main_path);

// The drop-in files of `main_path`, sorted: those entries of its .d directory whose names end
// in ".toml" (what they are is checked when they are read). Throws ConfigError naming the
// directory when it exists but is not a directory or cannot be listed.
[[nodiscard]] std::vector<std::string> dropin_files(const std::string& main_path);

// Where a region of a TOML document begins (line, column; 0, 0 if toml++ knows none).
[[nodiscard]] SourcePosition position_of(const toml::source_region& region);

// toml::parse with a syntax error as a ConfigError naming `name`, line and column.
[[nodiscard]] toml::table parse_toml(std::string_view text, const std::string& name);

// Moves `overlay` into `base`: a key in both that is a table in both merges recursively; any
// other key of overlay replaces base's (key and value, so both carry overlay's source).
void merge_into(toml::table& base, toml::table&& overlay);

struct LayeredToml {
  toml::table document;            // merged
  std::vector<std::string> files;  // every file read, in order: the main file first
};

// The main file and its drop-ins, read with read_config_file (regular file, size limit) and
// merged. Throws ConfigError naming the file at fault (and line for a syntax error).
[[nodiscard]] LayeredToml read_layered_toml(const std::string& main_path);

// The file a node came from (its source region's path); `fallback` when it has none.
[[nodiscard]] std::string file_of(const toml::node& node, const std::string& fallback);

// The last of `files` that set any value inside `node` (a table: at any depth), else fallback:
// for an error about a whole section, the layer that changed it last.
[[nodiscard]] std::string last_file_in(const toml::node& node, const std::vector<std::string>& files,
                                       const std::string& fallback);

}  // namespace cubed::config
