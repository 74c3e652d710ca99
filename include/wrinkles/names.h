// Every enum's names in one table per enum, which both prints and parses them: the
// command line, the rig file and the viewer all read these tables, so a name is written once.
//
// An enum E takes part by declaring, beside its definition,
//   inline constexpr NamedValue<E> kENames[] = {{E::a, "a"}, ...};   // every value, in order
//   constexpr std::span<const NamedValue<E>> name_table(E) { return kENames; }
// and to_string / parse_name / name_list below then work for it (found by argument-dependent lookup).
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace wr {

template <class E>
struct NamedValue {
  E value;
  const char* name;
};

template <class E>
concept NamedEnum = requires(E e) {
  { name_table(e) } -> std::convertible_to<std::span<const NamedValue<E>>>;
};

// The value's name; "?" for a value outside the table (a cast from a bad integer).
template <NamedEnum E>
constexpr const char* to_string(E value) {
  for (const NamedValue<E>& n : name_table(E{}))
    if (n.value == value) return n.name;
  return "?";
}

// Sets `out` to the value named `text` (exact, case-sensitive); false (out untouched) otherwise.
template <NamedEnum E>
constexpr bool parse_name(std::string_view text, E& out) {
  for (const NamedValue<E>& n : name_table(E{}))
    if (text == n.name) {
      out = n.value;
      return true;
    }
  return false;
}

// Every name in order, for messages: "a, b, c", or with last = " or ": "a, b or c".
template <NamedEnum E>
std::string name_list(const char* last = ", ") {
  const auto table = name_table(E{});
  std::string s;
  for (size_t i = 0; i < table.size(); ++i)
    s += (i == 0 ? "" : i + 1 == table.size() ? last : ", ") + std::string(table[i].name);
  return s;
}

}  // namespace wr
