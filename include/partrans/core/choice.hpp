#pragma once
// Named choices: the one table per user-facing choice (a kernel, a time scheme, a
// reconstruction method, ...) that gives each value its name, as case files, `--set` and
// messages spell it, and a line of documentation. Every reader of a choice looks the name
// up in its table, so a name that is not in the table is an error, never a silent default,
// and the valid names are written in one place. A table may give one value two names (an
// older spelling); the first is the value's name.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace partrans {

template <class T>
struct Choice {
  std::string_view name;  ///< as written in case files
  T value;
  std::string_view doc;   ///< one line, for messages and docs
};

/// The value named `name` in `table`, or nullopt.
template <class T, std::size_t N>
constexpr std::optional<T> find_choice(const std::array<Choice<T>, N>& table, std::string_view name) {
  for (const auto& c : table)
    if (c.name == name) return c.value;
  return std::nullopt;
}

/// The name of `value` in `table` (its first name); empty if the table lacks it.
template <class T, std::size_t N>
constexpr std::string_view choice_name(const std::array<Choice<T>, N>& table, const T& value) {
  for (const auto& c : table)
    if (c.value == value) return c.name;
  return {};
}

/// "a, b, c": the names of a table, for messages.
template <class T, std::size_t N>
std::string choice_names(const std::array<Choice<T>, N>& table) {
  std::string s;
  for (std::size_t i = 0; i < N; ++i) (s += i ? ", " : "") += table[i].name;
  return s;
}

}  // namespace partrans
