#include "config/table_reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "config/config_layers.hpp"
#include "hw/i2c_bus.hpp"

namespace cubed::config {

std::string NumberRange::text() const {
  return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
}

bool NumberRange::contains(double value) const noexcept {
  if (std::isnan(value)) return false;
  return (lo_open ? value > lo : value >= lo) && (hi_open ? value < hi : value <= hi);
}

std::string describe(const toml::node& node) {
  if (node.is_table()) return "a table";
  if (const auto* s = node.as_string()) return "\"" + s->get() + "\"";
  std::ostringstream text;
  if (const auto* i = node.as_integer()) text << i->get();
  else if (const auto* f = node.as_floating_point()) text << f->get();
  else if (const auto* b = node.as_boolean()) text << (b->get() ? "true" : "false");
  else if (const auto* a = node.as_array()) text << toml::toml_formatter(*a);  // TOML rendering
  else text << "a " << node.type();  // dates and times
  return text.str();
}

TableReader::TableReader(std::string file, const toml::table* table, std::string name,
                         SourcePosition where)
    : file_(std::move(file)), table_(table), name_(std::move(name)), where_(where) {}

std::string TableReader::dotted(std::string_view key) const {
  return name_.empty() ? std::string(key) : name_ + "." + std::string(key);
}

bool TableReader::has(std::string_view key) const { return table_ && table_->contains(key); }

std::optional<std::string> TableReader::string_value(std::string_view key) const {
  const toml::node* node = table_ ? table_->get(key) : nullptr;
  const auto* s = node ? node->as_string() : nullptr;
  return s ? std::optional<std::string>(s->get()) : std::nullopt;
}

SourcePosition TableReader::position_of(std::string_view key) const {
  if (table_ == nullptr) return where_;
  // The key's own position (where an editor should jump), else the value's.
  for (const auto& [k, node] : *table_)
    if (k.str() == key) {
      const SourcePosition at = config::position_of(k.source());
      return at.line != 0 ? at : config::position_of(node.source());
    }
  return config::position_of(table_->source());
}

std::string TableReader::file_of(std::string_view key) const {
  if (table_ == nullptr) return file_;
  // A drop-in's key carries that file's source (config_layers.hpp): name the file that set it.
  for (const auto& [k, node] : *table_)
    if (k.str() == key) {
      if (k.source().path && !k.source().path->empty()) return *k.source().path;
      return config::file_of(node, file_);
    }
  return config::file_of(*table_, file_);
}

void TableReader::fail(std::string_view key, std::string found, std::string expected) const {
  throw ConfigError(file_of(key), position_of(key), dotted(key), std::move(found), std::move(expected));
}

const toml::node* TableReader::lookup(std::string_view key) {
  read_.emplace_back(key);
  return table_ ? table_->get(key) : nullptr;
}

void TableReader::number(std::string_view key, double& out, NumberRange range, std::string_view unit) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return;
  const std::string expected = unit.empty() ? fmt::format("expected a number in {}", range.text())
                                            : fmt::format("expected a number of {} in {}", unit, range.text());
  double value = 0;
  if (const auto* i = node->as_integer()) value = double(i->get());
  else if (const auto* f = node->as_floating_point()) value = f->get();
  else fail(key, describe(*node), expected);
  if (!range.contains(value)) fail(key, describe(*node), expected);
  out = value;
}

void TableReader::number_exactly(std::string_view key, double& out, double value, std::string_view unit,
                                 std::string_view why) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return;
  const std::string expected = fmt::format("expected {} ({}){}", value, unit, why);
  double found = 0;
  if (const auto* i = node->as_integer()) found = double(i->get());
  else if (const auto* f = node->as_floating_point()) found = f->get();
  else fail(key, describe(*node), expected);
  if (found != value) fail(key, describe(*node), expected);
  out = value;
}

void TableReader::integer(std::string_view key, int64_t& out, int64_t lo, int64_t hi, std::string_view what) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return;
  const std::string expected = fmt::format("expected an integer {}in [{}, {}]",
                                           what.empty() ? "" : std::string(what) + " ", lo, hi);
  const auto* i = node->as_integer();
  if (i == nullptr || i->get() < lo || i->get() > hi) fail(key, describe(*node), expected);
  out = i->get();
}

void TableReader::boolean(std::string_view key, bool& out) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return;
  const auto* b = node->as_boolean();
  if (b == nullptr) fail(key, describe(*node), "expected true or false");
  out = b->get();
}

bool TableReader::read_string(std::string_view key, std::string& out) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return false;
  const auto* s = node->as_string();
  if (s == nullptr) fail(key, describe(*node), "expected a string");
  out = s->get();
  return true;
}

void TableReader::string(std::string_view key, std::string& out, bool (*valid)(const std::string&),
                         std::string_view expected) {
  std::string text = out;
  if (!read_string(key, text)) return;
  if (valid != nullptr && !valid(text)) fail(key, "\"" + text + "\"", "expected " + std::string(expected));
  out = text;
}

void TableReader::i2c_address(std::string_view key, uint16_t& out) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return;
  const char* expected = "expected a 7-bit I2C address in [0x08, 0x77]";
  const auto* i = node->as_integer();
  if (i == nullptr) fail(key, describe(*node), expected);
  if (!hw::is_device_address(i->get()))
    fail(key, i->get() >= 0 ? fmt::format("0x{:02X}", i->get()) : describe(*node), expected);
  out = uint16_t(i->get());
}

void TableReader::numbers3(std::string_view key, std::array<double, 3>& out, NumberRange range,
                           std::string_view unit) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return;
  const std::string expected = fmt::format("expected an array of 3 numbers{}{} (x, y, z), each in {}",
                                           unit.empty() ? "" : " of ", unit, range.text());
  const auto* array = node->as_array();
  if (array == nullptr || array->size() != 3) fail(key, describe(*node), expected);
  std::array<double, 3> values{};
  for (size_t i = 0; i < 3; ++i) {
    const toml::node& element = *array->get(i);
    if (const auto* n = element.as_integer()) values[i] = double(n->get());
    else if (const auto* f = element.as_floating_point()) values[i] = f->get();
    else fail(key, describe(*node), expected);
    if (!range.contains(values[i])) fail(key, describe(*node), expected);
  }
  out = values;
}

void TableReader::signs3(std::string_view key, std::array<double, 3>& out) {
  std::array<double, 3> values = out;
  numbers3(key, values, NumberRange{-1, 1}, "");
  for (double v : values)
    if (v != 1.0 && v != -1.0)
      fail(key, describe(*table_->get(key)), "expected an array of 3 signs (x, y, z), each 1 or -1");
  out = values;
}

void TableReader::signs3(std::string_view key, std::array<int, 3>& out) {
  std::array<double, 3> values{double(out[0]), double(out[1]), double(out[2])};
  signs3(key, values);
  for (size_t i = 0; i < 3; ++i) out[i] = int(values[i]);
}

TableReader TableReader::table(std::string_view key) {
  const toml::node* node = lookup(key);
  if (node == nullptr) return TableReader(file_, nullptr, dotted(key), position_of(key));
  if (!node->is_table()) fail(key, describe(*node), "expected a table");
  return TableReader(config::file_of(*node, file_), node->as_table(), dotted(key), config::position_of(node->source()));
}

void TableReader::require(std::string_view key, std::string_view expected) const {
  if (!has(key))
    throw ConfigError(table_ ? config::file_of(*table_, file_) : file_,
                      table_ ? config::position_of(table_->source()) : where_, dotted(key), {},
                      fmt::format("missing; this key is required: expected {}", expected));
}

void TableReader::finish() const {
  if (table_ == nullptr) return;
  for (const auto& [k, node] : *table_) {
    if (std::find(read_.begin(), read_.end(), k.str()) != read_.end()) continue;
    std::string known;
    for (const std::string& r : read_) known += (known.empty() ? "" : ", ") + r;
    fail(k.str(), {}, fmt::format("unknown key; {} has {}", name_.empty() ? "the file" : "[" + name_ + "]",
                                  known.empty() ? "no keys" : "the keys " + known));
  }
}

}  // namespace cubed::config
