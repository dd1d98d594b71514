#pragma once
/// One name per enumerator, declared once next to the enum and used everywhere: scenario files,
/// code, logs and summary.json.
///
/// An enum opts in by declaring, in its own namespace, a constexpr function found by argument-
/// dependent lookup:
///
///   enum class Reliability { best_effort, reliable };
///   constexpr auto enum_names(Reliability) {
///     return std::array{EnumName{Reliability::best_effort, "best_effort"},
///                       EnumName{Reliability::reliable, "reliable"}};
///   }
///
/// Then `to_name(Reliability::reliable)` is "reliable", `from_name<Reliability>("reliable")` the
/// value, and `names_list<Reliability>()` "best_effort or reliable" for error messages. Header-only
/// and dependency-free so every library (dds, config, control, analysis) can use it.
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace teleop {

/// One entry of an enum's name table.
template <typename E>
struct EnumName {
  E value;
  std::string_view name;
};
template <typename E>
EnumName(E, const char*) -> EnumName<E>;

/// The name of `value` in its enum's table; "?" if the table lacks it (a table out of date).
template <typename E>
constexpr std::string_view to_name(E value) {
  for (const auto& entry : enum_names(E{}))
    if (entry.value == value) return entry.name;
  return "?";
}

/// The enumerator named `name`, or nothing.
template <typename E>
constexpr std::optional<E> from_name(std::string_view name) {
  for (const auto& entry : enum_names(E{}))
    if (entry.name == name) return entry.value;
  return std::nullopt;
}

/// "a, b or c": the accepted names, for error messages and the schema.
template <typename E>
std::string names_list() {
  const auto table = enum_names(E{});
  std::string out;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (i > 0) out += (i + 1 == table.size()) ? " or " : ", ";
    out += table[i].name;
  }
  return out;
}

}  // namespace teleop
