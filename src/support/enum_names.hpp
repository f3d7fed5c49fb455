#pragma once
// Internal: enum tables instead of a switch per enum and direction: to_string from the names in
// declaration order, and lookups in (value, value) pair tables read both ways. Nothing checks at
// compile time that a table lists every enumerator: test_enum_names checks each public to_string
// over every enumerator.
#include <cstddef>
#include <string>
#include <utility>

namespace amrrt::support {

/// The name of `value` in `table` (pairs of value and name), or `fallback` when it is not listed.
template <class Enum, class Name, std::size_t N>
Name lookup(const std::pair<Enum, Name> (&table)[N], Enum value, Name fallback) {
  for (const auto& [key, name] : table)
    if (key == value) return name;
  return fallback;
}

/// to_string through the names of an enum's enumerators in declaration order (values 0, 1, ...):
/// names[value], or "unknown" past the end.
template <class Enum, std::size_t N>
std::string enum_name(const char* const (&names)[N], Enum value) {
  const auto index = static_cast<std::size_t>(value);
  return index < N ? names[index] : "unknown";
}

}  // namespace amrrt::support
