#pragma once
// Flag validators for every app. CLI11's own ranges let NaN through (every comparison with NaN is
// false) and print their bounds with %f (DBL_MAX in 300 digits); these refuse NaN and infinities,
// name the flag's value and print bounds as a person writes them.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace cacc::apps {

namespace detail {
inline std::string number_text(double v) {
  if (v == std::numeric_limits<double>::max()) return "any";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
} // namespace detail

/// A finite real number in [lo, hi] (lo excluded when `lo_open`).
inline CLI::Validator real_range(double lo, double hi = std::numeric_limits<double>::max(),
                                 bool lo_open = false) {
  const std::string bounds =
      (lo_open ? "> " : ">= ") + detail::number_text(lo) +
      (hi == std::numeric_limits<double>::max() ? std::string()
                                                : " and <= " + detail::number_text(hi));
  return CLI::Validator(
      [=](std::string& in) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(in, v)) return "'" + in + "' is not a number";
        if (!std::isfinite(v)) return "'" + in + "' is not a finite number";
        if (v < lo || v > hi || (lo_open && v == lo)) return in + " is not " + bounds;
        return {};
      },
      "NUMBER " + bounds);
}

/// An integer in [lo, hi] (no fraction, no sign wrapped into an unsigned flag).
inline CLI::Validator integer_range(long long lo,
                                    long long hi = std::numeric_limits<long long>::max()) {
  const std::string bounds =
      ">= " + std::to_string(lo) +
      (hi == std::numeric_limits<long long>::max() ? std::string()
                                                   : " and <= " + std::to_string(hi));
  return CLI::Validator(
      [=](std::string& in) -> std::string {
        long long v = 0;
        if (!CLI::detail::lexical_cast(in, v)) return "'" + in + "' is not an integer";
        if (v < lo || v > hi) return in + " is not " + bounds;
        return {};
      },
      "INTEGER " + bounds);
}

inline CLI::Validator positive_real() {
  return real_range(0, std::numeric_limits<double>::max(), true);
}
inline CLI::Validator non_negative_real() { return real_range(0); }

} // namespace cacc::apps
