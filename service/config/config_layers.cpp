#include "config/config_layers.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "config/config_file.hpp"

namespace cubed::config {
namespace {

namespace fs = std::filesystem;

bool ends_with_toml(const std::string& name) {
  constexpr std::string_view suffix = ".toml";
  return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Index in `files` of the last file that set a value inside `node`, or -1.
long last_index(const toml::node& node, const std::vector<std::string>& files) {
  long last = -1;
  const auto consider = [&](const toml::source_region& region) {
    if (!region.path) return;
    const auto it = std::find(files.begin(), files.end(), *region.path);
    if (it != files.end()) last = std::max(last, long(it - files.begin()));
  };
  if (const toml::table* table = node.as_table()) {
    for (const auto& [key, child] : *table) {
      consider(key.source());
      last = std::max(last, last_index(child, files));
    }
  } else {
    consider(node.source());
  }
  return last;
}

}  // namespace

SourcePosition position_of(const toml::source_region& region) {
  return SourcePosition{uint32_t(region.begin.line), uint32_t(region.begin.column)};
}

std::string dropin_directory(const std::string& main_path) { return main_path + ".d"; }

std::vector<std::string> dropin_files(const std::string& main_path) {
  const std::string dir = dropin_directory(main_path);
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (status.type() == fs::file_type::not_found) return {};
  if (ec) throw ConfigError(dir, {}, {}, {}, "cannot stat the drop-in directory: " + ec.message());
  if (status.type() != fs::file_type::directory)
    throw ConfigError(dir, {}, {}, {}, "expected a directory of drop-in *.toml files (or nothing there)");
  std::vector<std::string> names;
  fs::directory_iterator it(dir, ec);
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (ends_with_toml(name)) names.push_back(name);
  }
  if (ec) throw ConfigError(dir, {}, {}, {}, "cannot list the drop-in directory: " + ec.message());
  std::sort(names.begin(), names.end());  // std::string's order is the bytes' (char_traits)
  for (std::string& name : names) name = dir + "/" + name;
  return names;
}

toml::table parse_toml(std::string_view text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& error) {
    throw ConfigError(name, position_of(error.source()), {}, {},
                      "TOML syntax error: " + std::string(error.description()));
  }
}

void merge_into(toml::table& base, toml::table&& overlay) {
  for (auto&& [key, node] : overlay) {
    toml::node* existing = base.get(key.str());
    if (existing != nullptr && existing->is_table() && node.is_table()) {
      merge_into(*existing->as_table(), std::move(*node.as_table()));
      continue;
    }
    // erase first: insert_or_assign would keep base's key, and with it base's source region.
    base.erase(key.str());
    base.insert(key, std::move(node));
  }
}

LayeredToml read_layered_toml(const std::string& main_path) {
  LayeredToml layered;
  layered.document = parse_toml(read_config_file(main_path), main_path);
  layered.files.push_back(main_path);
  for (const std::string& path : dropin_files(main_path)) {
    merge_into(layered.document, parse_toml(read_config_file(path), path));
    layered.files.push_back(path);
  }
  return layered;
}

std::string file_of(const toml::node& node, const std::string& fallback) {
  const auto& path = node.source().path;
  return path && !path->empty() ? *path : fallback;
}

std::string last_file_in(const toml::node& node, const std::vector<std::string>& files,
                         const std::string& fallback) {
  const long last = last_index(node, files);
  return last < 0 ? fallback : files[size_t(last)];
}

}  // namespace cubed::config
