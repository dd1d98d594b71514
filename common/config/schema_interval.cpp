// schema::numeric_interval: the interval a schema node's `range` text states (config/schema.hpp).
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "config/schema_node.hpp"

namespace teleop::config::schema {

namespace {
/// A plain number ("-10", "0.5", "1e6") or a power of two ("2^53") at the front of `text`, which it
/// consumes; nothing (and `text` untouched) otherwise.
std::optional<double> take_number(std::string_view& text) {
  std::size_t n = 0;
  while (n < text.size() && (std::isdigit(static_cast<unsigned char>(text[n])) || std::strchr("+-.eE", text[n]) != nullptr))
    ++n;
  if (n == 0) return std::nullopt;
  const std::string digits(text.substr(0, n));
  char* end = nullptr;
  double v = std::strtod(digits.c_str(), &end);
  if (end != digits.c_str() + digits.size() || !std::isfinite(v)) return std::nullopt;
  text.remove_prefix(n);
  if (!text.empty() && text.front() == '^') {
    text.remove_prefix(1);
    const auto exponent = take_number(text);
    if (!exponent || v != 2) return std::nullopt;
    v = std::ldexp(1.0, static_cast<int>(*exponent));
  }
  return v;
}
}  // namespace

std::optional<Interval> numeric_interval(std::string_view range) {
  if (range.size() < 5 || (range.front() != '[' && range.front() != '(')) return std::nullopt;
  Interval in;
  in.lo_open = range.front() == '(';
  range.remove_prefix(1);
  const auto lo = take_number(range);
  if (!lo || range.substr(0, 2) != ", ") return std::nullopt;
  range.remove_prefix(2);
  const auto hi = take_number(range);
  if (!hi || range.empty() || (range.front() != ']' && range.front() != ')')) return std::nullopt;
  in.hi_open = range.front() == ')';
  range.remove_prefix(1);
  if (!range.empty() && range.substr(0, 2) != ", ") return std::nullopt;
  if (*lo > *hi) return std::nullopt;
  in.lo = *lo;
  in.hi = *hi;
  return in;
}

}  // namespace teleop::config::schema
