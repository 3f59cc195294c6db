// Checks of command-line numbers whose messages say in plain words what was expected (CLI11 validators).
#pragma once

#include <charconv>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "number_format.h"

namespace shbake::cli {

namespace detail {
/// The whole string as a finite number, or false.
inline bool parse_number(const std::string& s, double& v) {
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, v);
  return ec == std::errc() && ptr == end && std::isfinite(v);
}
}  // namespace detail

/// A number in [lo, hi] (either bound may be open-ended: use -inf or inf); `what` names it in the
/// message, e.g. "a number greater than 0".
inline CLI::Validator number(double lo, double hi, bool lo_open, const std::string& what) {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0;
        if (!detail::parse_number(s, v)) return "expected " + what + ", got '" + s + "'";
        if (v < lo || v > hi || (lo_open && v == lo)) return "expected " + what + ", got " + s;
        return {};
      },
      what);
}
inline CLI::Validator positive() { return number(0, INFINITY, true, "a number greater than 0"); }
inline CLI::Validator non_negative() { return number(0, INFINITY, false, "a number of at least 0"); }
inline CLI::Validator between(double lo, double hi) {
  return number(lo, hi, false, "a number from " + format_double(lo) + " to " + format_double(hi));
}

/// Splits "a,b,c" into numbers; false unless every field is a finite number and the count is one of `counts`.
inline bool parse_list(const std::string& s, std::vector<double>& out, std::initializer_list<size_t> counts) {
  out.clear();
  size_t start = 0;
  while (true) {
    const size_t comma = s.find(',', start);
    double v = 0;
    if (!detail::parse_number(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start), v)) return false;
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  for (size_t c : counts)
    if (out.size() == c) return true;
  return false;
}

}  // namespace shbake::cli
