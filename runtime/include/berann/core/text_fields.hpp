/// @file
/// Small helpers the input parsers and writers share: splitting on a separator and strict
/// number parsing (std::from_chars, no locale, the whole field must be consumed; "nan" and
/// "inf" are not numbers here, so no parser downstream ever sees a non-finite value), all
/// allocation-free; and writing a number in fixed notation at any magnitude (append_fixed).
/// Not a general tokenizer: no quoting, no escapes.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace berann::text {

/// Calls fn(field) for each field of `s` split on `sep`, in order; stops early when fn
/// returns false. Returns the number of fields visited.
template <typename Fn>
int for_each_field(std::string_view s, char sep, Fn&& fn) {
  int n = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(sep, start);
    const std::string_view field =
        s.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    ++n;
    if (!fn(field) || end == std::string_view::npos) return n;
    start = end + 1;
  }
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() &&
         (s.front() == ' ' || s.front() == '\t' || s.front() == '\r' || s.front() == '\n'))
    s.remove_prefix(1);
  while (!s.empty() &&
         (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n'))
    s.remove_suffix(1);
  return s;
}

inline std::optional<double> to_double(std::string_view s) {
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

inline std::optional<std::int64_t> to_int(std::string_view s, int base = 10) {
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

inline std::optional<std::uint64_t> to_uint(std::string_view s, int base = 10) {
  if (s.empty()) return std::nullopt;
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

/// Appends `v` with `decimals` (0..17) digits after the point, as printf's "%.*f" without a
/// locale, at any magnitude: 1e300 is written with all of its 301 digits, where a fixed-size
/// snprintf buffer would cut the line short and it would no longer parse back. Non-finite
/// values are written "nan", "inf", "-inf".
inline void append_fixed(std::string& out, double v, int decimals) {
  /// Sign, the integer digits of the largest double, the point, the decimals.
  char buf[1 + std::numeric_limits<double>::max_exponent10 + 1 + 1 + 17];
  const int precision = decimals < 0 ? 0 : (decimals > 17 ? 17 : decimals);
  const auto [end, ec] =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, precision);
  out.append(buf, ec == std::errc() ? end : buf);
}

inline int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace berann::text
