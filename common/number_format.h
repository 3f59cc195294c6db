// format_double / parse_double: the text of a double in our output files, shortest form that reads back bit for bit.
//
// Every number that goes into a file's metadata (PLY comments, VDB string metadata, the camera
// string) goes through format_double. std::to_string keeps 6 decimals (a voxel of 1e-7 became
// "0.000000") and "%.9g" keeps 9 digits, where a double needs up to 17; std::to_chars gives the
// shortest text that parses back to the same double ("0.1", "1e-07", "0.3333333333333333"), and,
// unlike printf and streams, it ignores the locale, so a reader always sees '.' as the decimal point.
#pragma once

#include <charconv>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace shbake {

/// The shortest decimal text that reads back (strtod, std::from_chars, Python's float) as exactly
/// `x`; "nan", "inf" or "-inf" for the non-finite (callers that write files refuse those earlier).
inline std::string format_double(double x) {
  char buf[32];  // the longest shortest form, e.g. "-2.2250738585072014e-308", has 24 characters
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

/// The double `text` spells, all of it (an optional leading '+' allowed), or nothing when it is not
/// a number or out of range. Unlike std::stod it accepts subnormal values, which format_double can
/// write, and it ignores the locale.
inline std::optional<double> parse_double(std::string_view text) {
  if (text.size() >= 2 && text[0] == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  double x = 0;
  const std::from_chars_result r = std::from_chars(text.data(), text.data() + text.size(), x);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || text.empty()) return std::nullopt;
  return x;
}

}  // namespace shbake
