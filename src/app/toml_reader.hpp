#pragma once
// Checked access to one TOML table of a case file: every key must be one of the table's
// valid keys, every value of the expected type; errors name the file, line and key.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "partrans/core/choice.hpp"
#include "partrans/core/error.hpp"

namespace partrans::app::detail {

/// Levenshtein distance, for "did you mean" suggestions.
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diag = up;
    }
  }
  return row[b.size()];
}

inline std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? sep : "") + items[i];
  return s;
}

class TableReader {
public:
  /// `where` is the table's name as written in the file ("time", "inflow[2]").
  TableReader(const toml::table& table, std::string file, std::string where,
              std::vector<std::string> valid_keys)
      : table_(table), file_(std::move(file)), where_(std::move(where)), valid_(std::move(valid_keys)) {
    for (const auto& [key, node] : table_) {
      const std::string k(key.str());
      if (std::find(valid_.begin(), valid_.end(), k) != valid_.end()) continue;
      std::string hint;
      std::size_t best = 3;
      for (const auto& v : valid_)
        if (const std::size_t d = edit_distance(k, v); d < best) best = d, hint = v;
      throw ConfigError(fmt::format("{}unknown key '{}' in {}{}; valid keys: {}", at(node), k, label(),
                                    hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint),
                                    join(valid_)));
    }
  }

  bool has(const char* key) const { return table_.contains(key); }
  const toml::table& table() const { return table_; }
  const std::string& file() const { return file_; }

  /// "file:line:col: " for a node, "file: " when the position is unknown.
  std::string at(const toml::node& node) const {
    const auto& src = node.source();
    if (src.begin.line == 0) return file_ + ": ";
    return fmt::format("{}:{}:{}: ", file_, src.begin.line, src.begin.column);
  }
  std::string at_table() const { return at(table_); }
  std::string label() const { return where_.empty() ? "the top level" : "[" + where_ + "]"; }
  std::string key_label(const char* key) const {
    return where_.empty() ? std::string(key) : where_ + "." + key;
  }

  const toml::node& node(const char* key) const { return *table_.get(key); }

  /// A finite number (TOML's nan and inf are refused: no key of a case takes them).
  double number(const char* key, std::optional<double> fallback = std::nullopt) const {
    const toml::node* n = table_.get(key);
    if (!n) return fallback ? *fallback : missing<double>(key, "a number");
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) {
      if (!std::isfinite(*v)) throw wrong_type(*n, key, "a finite number");
      return *v;
    }
    throw wrong_type(*n, key, "a number");
  }
  double positive(const char* key, std::optional<double> fallback = std::nullopt) const {
    const double v = number(key, fallback);
    if (!(v > 0)) throw ConfigError(fmt::format("{}{}: expected a positive number, got {}", where(key), key_label(key), v));
    return v;
  }
  std::size_t count(const char* key, std::optional<std::size_t> fallback = std::nullopt) const {
    const toml::node* n = table_.get(key);
    if (!n) return fallback ? *fallback : missing<std::size_t>(key, "a non-negative integer");
    if (!n->is_integer() || *n->value<std::int64_t>() < 0) throw wrong_type(*n, key, "a non-negative integer");
    return static_cast<std::size_t>(*n->value<std::int64_t>());
  }
  bool boolean(const char* key, bool fallback) const {
    const toml::node* n = table_.get(key);
    if (!n) return fallback;
    if (!n->is_boolean()) throw wrong_type(*n, key, "true or false");
    return *n->value<bool>();
  }
  std::string string(const char* key, std::optional<std::string> fallback = std::nullopt) const {
    const toml::node* n = table_.get(key);
    if (!n) return fallback ? *fallback : missing<std::string>(key, "a string");
    if (!n->is_string()) throw wrong_type(*n, key, "a string");
    return *n->value<std::string>();
  }
  /// The value a choice table names: a name outside the table is an error naming the key
  /// and the valid names, never a default. `count` limits the table to its first entries
  /// (the faces of a 2D case).
  template <class T, std::size_t N>
  T choice(const char* key, const std::array<Choice<T>, N>& table,
           std::type_identity_t<std::optional<T>> fallback = std::nullopt, std::size_t count = N) const {
    const toml::node* n = table_.get(key);
    if (!n && fallback) return *fallback;
    return choice_value(key, table, string(key), count);
  }
  /// The same for a name taken from an array of strings (`what` names it in messages).
  template <class T, std::size_t N>
  T choice_value(const char* key, const std::array<Choice<T>, N>& table, const std::string& name,
                 std::size_t count = N) const {
    for (std::size_t i = 0; i < count && i < N; ++i)
      if (table[i].name == name) return table[i].value;
    std::vector<std::string> names;
    for (std::size_t i = 0; i < count && i < N; ++i) names.emplace_back(table[i].name);
    throw ConfigError(fmt::format("{}{}: '{}' is not one of: {}", where(key), key_label(key), name, join(names)));
  }
  /// A string that must be one of `choices` (a list known only at run time: the formats of
  /// the reader registry).
  std::string choice(const char* key, const std::vector<std::string>& choices,
                     std::optional<std::string> fallback = std::nullopt) const {
    const std::string v = string(key, fallback);
    if (std::find(choices.begin(), choices.end(), v) == choices.end())
      throw ConfigError(fmt::format("{}{}: '{}' is not one of: {}", where(key), key_label(key), v, join(choices)));
    return v;
  }
  /// An array of finite numbers; `size` 0 accepts any length.
  std::vector<double> numbers(const char* key, std::size_t size, std::vector<double> fallback = {}) const {
    const toml::node* n = table_.get(key);
    if (!n) return fallback;
    const std::string expected = size ? fmt::format("an array of {} numbers", size) : "an array of numbers";
    const toml::array* arr = n->as_array();
    if (!arr || (size && arr->size() != size)) throw wrong_type(*n, key, expected);
    std::vector<double> out;
    for (const auto& e : *arr) {
      if (!e.is_number()) throw wrong_type(*n, key, expected);
      if (!std::isfinite(*e.value<double>()))
        throw ConfigError(fmt::format("{}{}: expected finite numbers, got {} as element {}", at(*n), key_label(key),
                                      *e.value<double>(), out.size() + 1));
      out.push_back(*e.value<double>());
    }
    return out;
  }
  std::vector<std::size_t> counts(const char* key, std::size_t size) const {
    const toml::node* n = table_.get(key);
    if (!n) return {};
    const std::string expected = fmt::format("an array of {} integers of at least 2", size);
    const toml::array* arr = n->as_array();
    if (!arr || arr->size() != size) throw wrong_type(*n, key, expected);
    std::vector<std::size_t> out;
    double nodes = 1;
    for (const auto& e : *arr) {
      if (!e.is_integer() || *e.value<std::int64_t>() < 2) throw wrong_type(*n, key, expected);
      out.push_back(static_cast<std::size_t>(*e.value<std::int64_t>()));
      nodes *= double(out.back());
    }
    // A shape is a grid's nodes: beyond 2^32 of them its arrays would not fit in memory.
    if (nodes > 4294967296.0)
      throw ConfigError(fmt::format("{}{}: {:.3g} nodes in all; at most 2^32 (4.29e9)", at(*n), key_label(key), nodes));
    return out;
  }
  std::vector<std::string> strings(const char* key) const {
    const toml::node* n = table_.get(key);
    if (!n) return {};
    const toml::array* arr = n->as_array();
    if (!arr) throw wrong_type(*n, key, "an array of strings");
    std::vector<std::string> out;
    for (const auto& e : *arr) {
      if (!e.is_string()) throw wrong_type(*n, key, "an array of strings");
      out.push_back(*e.value<std::string>());
    }
    return out;
  }
  /// A sub-table, or null when absent; throws if the key holds something else.
  const toml::table* subtable(const char* key) const {
    const toml::node* n = table_.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) throw wrong_type(*n, key, "a table");
    return n->as_table();
  }

  ConfigError error(const char* key, const std::string& what) const {
    return ConfigError(fmt::format("{}{}: {}", where(key), key_label(key), what));
  }

private:
  std::string where(const char* key) const {
    const toml::node* n = table_.get(key);
    return n ? at(*n) : at_table();
  }
  template <class T>
  [[noreturn]] T missing(const char* key, const char* expected) const {
    throw ConfigError(fmt::format("{}missing key '{}' in {}: expected {}", at_table(), key, label(), expected));
  }
  ConfigError wrong_type(const toml::node& n, const char* key, const std::string& expected) const {
    return ConfigError(fmt::format("{}{}: expected {}, got {}", at(n), key_label(key), expected, describe(n)));
  }
  static std::string describe(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return fmt::format("the string \"{}\"", *n.value<std::string>());
      case toml::node_type::integer: return fmt::format("the integer {}", *n.value<std::int64_t>());
      case toml::node_type::floating_point: return fmt::format("the number {}", *n.value<double>());
      case toml::node_type::boolean: return *n.value<bool>() ? "true" : "false";
      case toml::node_type::array: return fmt::format("an array of {} element(s)", n.as_array()->size());
      case toml::node_type::table: return "a table";
      default: return "a date or time";
    }
  }

  const toml::table& table_;
  std::string file_, where_;
  std::vector<std::string> valid_;
};

}  // namespace partrans::app::detail
