// A small typed reader over one toml++ table: each call reads one key, checks its type and its
// range, and stores it into the component's parameter struct; a key that is absent keeps the
// struct's default. finish() then rejects every key nobody read (a typo must not be ignored).
// Every failure is a ConfigError naming file, line, column, the key's full dotted name, what was
// found and what was expected; the file is the one that set the key (a drop-in's, if it did).
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "config/config_error.hpp"
#include "config/number_range.hpp"

namespace cubed::config {

class TableReader {
 public:
  // table == nullptr: the section is absent; reads keep defaults, required keys fail.
  TableReader(std::string file, const toml::table* table, std::string name, SourcePosition where);

  const std::string& name() const noexcept { return name_; }
  bool present() const noexcept { return table_ != nullptr; }
  const toml::table* node() const noexcept { return table_; }  // nullptr if absent
  bool has(std::string_view key) const;
  // The key's string value without reading it (nullopt if absent or not a string): for a check
  // that must come before the typed read.
  std::optional<std::string> string_value(std::string_view key) const;

  // unit: how the message names the unit, e.g. "milliseconds" ("a number of milliseconds in
  // [1, 100]"); empty for a plain number. Integers are accepted as numbers.
  void number(std::string_view key, double& out, NumberRange range, std::string_view unit);
  // A number that has one right value (set by something else, e.g. a chip's fixed rate): any
  // other value, or another type, is "expected <value> (<unit>)<why>".
  void number_exactly(std::string_view key, double& out, double value, std::string_view unit, std::string_view why);
  void integer(std::string_view key, int64_t& out, int64_t lo, int64_t hi, std::string_view what);
  template <typename Int>
  void integer(std::string_view key, Int& out, int64_t lo, int64_t hi, std::string_view what) {
    int64_t value = int64_t(out);
    integer(key, value, lo, hi, what);
    out = Int(value);
  }
  void boolean(std::string_view key, bool& out);
  // A string with a free-form check: `valid` returns true if acceptable; `expected` describes it.
  void string(std::string_view key, std::string& out, bool (*valid)(const std::string&),
              std::string_view expected);
  // One of a fixed set of strings mapped to an enum.
  template <typename E>
  void choice(std::string_view key, E& out, std::initializer_list<std::pair<std::string_view, E>> options) {
    std::string text;
    std::string expected;
    for (const auto& [word, value] : options) {
      expected += (expected.empty() ? "\"" : " or \"") + std::string(word) + "\"";
      if (value == out) text = word;
    }
    if (!read_string(key, text)) return;
    for (const auto& [word, value] : options)
      if (text == word) {
        out = value;
        return;
      }
    fail(key, "\"" + text + "\"", "expected " + expected);
  }
  // A 7-bit I²C device address, [0x08, 0x77] (0x00-0x07 and 0x78-0x7F are reserved by the
  // I²C specification, UM10204 §3.1.12).
  void i2c_address(std::string_view key, uint16_t& out);
  // Exactly three numbers, each in range: a per-axis x, y, z value.
  void numbers3(std::string_view key, std::array<double, 3>& out, NumberRange range, std::string_view unit);
  // Exactly three signs, each +1 or -1 (integers, or floats equal to them).
  void signs3(std::string_view key, std::array<double, 3>& out);
  void signs3(std::string_view key, std::array<int, 3>& out);

  // A nested table; absent → an absent reader. Marks the key as read.
  TableReader table(std::string_view key);
  // For a key whose absence is an error.
  void require(std::string_view key, std::string_view expected) const;
  // Rejects every key that no call above has read.
  void finish() const;

  [[noreturn]] void fail(std::string_view key, std::string found, std::string expected) const;
  SourcePosition position_of(std::string_view key) const;
  // The file that set the key (with drop-ins, not always the table's), else the table's.
  std::string file_of(std::string_view key) const;
  std::string dotted(std::string_view key) const;

 private:
  const toml::node* lookup(std::string_view key);  // marks read
  bool read_string(std::string_view key, std::string& out);

  std::string file_;
  const toml::table* table_;
  std::string name_;  // dotted name of this table, "" for the root
  SourcePosition where_;
  std::vector<std::string> read_;
};

// What a value looks like in a message: 0, 2.5, "fake", a table, an array [1, 2].
std::string describe(const toml::node& node);

}  // namespace cubed::config
